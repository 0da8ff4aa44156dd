//! The house's rules, checked over the source's own paths: no import
//! cycle between files, and no room importing a room above it
//! (ARCHITECTURE.md, "Layout": `cli` -> `nodes` -> `study` -> the role
//! cores -> `config` -> `estimate`/`sim`/`fit` -> `plan` -> `model` ->
//! `terrain`).
//!
//! Every `crate::`, `super::`, `self::` and (in the binary) `slipnav::`
//! path in a file's code, outside comments and its `#[cfg(test)]` module,
//! is resolved to the file that defines it; a name that a module only
//! imports or re-exports is followed to the file it comes from, and a
//! module's re-exports (`pub use`, its face) are no arrows. Test files (`tests.rs`) are no rooms.
#![expect(
    clippy::expect_used,
    reason = "test: an unreadable source tree aborts the test"
)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The rooms from the ground up; a room may import only rooms of a lower
/// rank. `bench` is the harness that `slipnav bench` and bench/ share.
const RANKS: &[(&str, u32)] = &[
    ("rng", 0),
    ("text", 0),
    ("terrain", 1),
    ("model", 2),
    ("plan", 3),
    ("estimate", 4),
    ("sim", 4),
    ("fit", 4),
    ("config", 5),
    ("system", 6),
    ("study", 7),
    ("bench", 7),
    ("nodes", 8),
    ("lib", 9),
    ("cli", 10),
    ("main", 11),
];

#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Module {
    bin: bool,
    path: Vec<String>,
}

#[derive(Debug)]
struct SourceFile {
    file: PathBuf,
    module: Module,
    /// Every path of its code: (is a re-export, path), read once.
    paths: Vec<(bool, String)>,
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let mut entries: Vec<_> = std::fs::read_dir(&d)
            .expect("read a source folder")
            .map(|e| e.expect("a folder entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                out.push(p);
            }
        }
    }
}

fn module_of(file: &Path) -> Option<Module> {
    let rel = file.strip_prefix(src_dir()).ok()?;
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    let last = parts.pop()?;
    let stem = last.strip_suffix(".rs")?.to_string();
    if stem == "tests" || parts.iter().any(|p| p == "tests") {
        return None;
    }
    let bin = matches!(parts.first().map(String::as_str), Some("cli"))
        || (parts.is_empty() && (stem == "main" || stem == "cli"));
    if !(parts.is_empty() && (stem == "lib" || stem == "main") || stem == "mod") {
        parts.push(stem);
    }
    Some(Module { bin, path: parts })
}

/// The code without comments, string contents and the test module.
fn code_of(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let bytes: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let next = bytes.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < bytes.len() && bytes[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0usize;
            while i < bytes.len() {
                if bytes[i] == '/' && bytes.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if bytes[i] == '*' && bytes.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == '"' {
            out.push('"');
            i += 1;
            while i < bytes.len() && bytes[i] != '"' {
                if bytes[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            out.push('"');
            i += 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    // The test module is no part of the house.
    let mut kept = String::with_capacity(out.len());
    let mut lines = out.lines().peekable();
    while let Some(line) = lines.next() {
        if line.trim() == "#[cfg(test)]"
            && lines
                .peek()
                .is_some_and(|l| l.trim_start().starts_with("mod tests") && l.trim_end().ends_with('{'))
        {
            break;
        }
        kept.push_str(line);
        kept.push('\n');
    }
    kept
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Expands `a::{b, c::{d, e}}` into the paths `a::b`, `a::c::d`, `a::c::e`.
fn expand(tree: &str) -> Vec<String> {
    let tree: String = tree
        .replace(" as ", "@")
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    let mut out = Vec::new();
    let mut work = vec![tree];
    while let Some(t) = work.pop() {
        let Some(open) = t.find('{') else {
            out.push(t);
            continue;
        };
        let prefix = &t[..open];
        let inner = &t[open + 1..t.rfind('}').unwrap_or(t.len())];
        let mut depth = 0;
        let mut start = 0;
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    work.push(format!("{prefix}{}", &inner[start..i]));
                    start = i + 1;
                }
                _ => {}
            }
        }
        work.push(format!("{prefix}{}", &inner[start..]));
    }
    out.into_iter()
        .map(|p| p.split('@').next().unwrap_or("").to_string())
        .filter(|p| !p.is_empty() && !p.ends_with("::"))
        .collect()
}

/// (is a re-export, path) for every path of the code.
fn paths_of(code: &str) -> Vec<(bool, String)> {
    let mut found = Vec::new();
    // `use` items, possibly over several lines.
    let mut rest = code;
    let mut uses_removed = String::with_capacity(code.len());
    while let Some(at) = find_use(rest) {
        uses_removed.push_str(&rest[..at.start]);
        let Some(end) = rest[at.body..].find(';') else {
            break;
        };
        let tree = &rest[at.body..at.body + end];
        for p in expand(tree) {
            found.push((at.public, p));
        }
        rest = &rest[at.body + end + 1..];
    }
    uses_removed.push_str(rest);
    // Paths written out in the code.
    let chars: Vec<char> = uses_removed.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let starts_word = i == 0 || !(is_ident(chars[i - 1]) || chars[i - 1] == ':');
        if starts_word && is_ident(chars[i]) {
            let mut j = i;
            while j < chars.len()
                && (is_ident(chars[j]) || (chars[j] == ':' && chars.get(j + 1) == Some(&':')))
            {
                j += if chars[j] == ':' { 2 } else { 1 };
            }
            let word: String = chars[i..j].iter().collect();
            if ["crate::", "super::", "self::", "slipnav::"]
                .iter()
                .any(|r| word.starts_with(r))
            {
                found.push((false, word.trim_end_matches(':').to_string()));
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    found
}

struct UseAt {
    start: usize,
    body: usize,
    public: bool,
}

fn find_use(code: &str) -> Option<UseAt> {
    let mut from = 0;
    while let Some(rel) = code[from..].find("use ") {
        let at = from + rel;
        let before = &code[..at];
        let line_start = before.rfind('\n').map_or(0, |n| n + 1);
        let lead = code[line_start..at].trim();
        let lead_ok = lead.is_empty() || lead == "pub" || lead.starts_with("pub(");
        let boundary = at == 0 || !is_ident(code[..at].chars().next_back().unwrap_or(' '));
        if lead_ok && boundary {
            return Some(UseAt {
                start: line_start,
                body: at + 4,
                public: lead == "pub",
            });
        }
        from = at + 4;
    }
    None
}

struct House {
    files: Vec<SourceFile>,
    by_module: BTreeMap<Module, usize>,
}

impl House {
    fn read() -> Self {
        let mut paths = Vec::new();
        rust_files(&src_dir(), &mut paths);
        let sources = paths.into_iter().map(|file| {
            let text = std::fs::read_to_string(&file).expect("read a source file");
            (file, text)
        });
        Self::of(sources.collect())
    }

    /// The house of these files (paths under `src_dir()`) and their text.
    fn of(sources: Vec<(PathBuf, String)>) -> Self {
        let mut files = Vec::new();
        for (file, text) in sources {
            let Some(module) = module_of(&file) else { continue };
            files.push(SourceFile {
                file,
                module,
                paths: paths_of(&code_of(&text)),
            });
        }
        let by_module = files
            .iter()
            .enumerate()
            .map(|(i, f)| (f.module.clone(), i))
            .collect();
        Self { files, by_module }
    }

    /// The absolute segments of `path` as written in the file `from`.
    fn absolute(&self, from: &Module, path: &str) -> Option<(bool, Vec<String>)> {
        let segs: Vec<String> = path.split("::").map(str::to_string).collect();
        // `super` pops one segment of the module's path, for a file module
        // and a directory module alike.
        let mut base = from.path.clone();
        match segs.first().map(String::as_str) {
            Some("crate") => Some((from.bin, segs[1..].to_vec())),
            Some("slipnav") if from.bin => Some((false, segs[1..].to_vec())),
            Some("self") => {
                base.extend(segs[1..].iter().cloned());
                Some((from.bin, base))
            }
            Some("super") => {
                let mut k = 0;
                while segs.get(k).map(String::as_str) == Some("super") {
                    base.pop()?;
                    k += 1;
                }
                base.extend(segs[k..].iter().cloned());
                Some((from.bin, base))
            }
            Some(first) => {
                // A path relative to the module: its own child module.
                let mut child = from.path.clone();
                child.push(first.to_string());
                let child = Module {
                    bin: from.bin,
                    path: child,
                };
                self.by_module.contains_key(&child).then(|| {
                    base.extend(segs.iter().cloned());
                    (from.bin, base)
                })
            }
            None => None,
        }
    }

    /// The file that defines `segs`, following re-exports.
    fn resolve(&self, bin: bool, segs: &[String]) -> Option<usize> {
        let mut segs = segs.to_vec();
        let mut bin = bin;
        for _hop in 0..16 {
            // Longest prefix that is a module file.
            let mut found = None;
            for n in (0..=segs.len()).rev() {
                let m = Module {
                    bin,
                    path: segs[..n].to_vec(),
                };
                if let Some(&i) = self.by_module.get(&m) {
                    found = Some((i, n));
                    break;
                }
            }
            let (file, n) = found?;
            let Some(name) = segs.get(n) else {
                return Some(file);
            };
            // A name the module re-exports: follow it.
            let module = self.files[file].module.clone();
            let mut next = None;
            // Private imports count too: a child's `super::X` may name what
            // its parent only imported.
            for (_, p) in &self.files[file].paths {
                let p = p.clone();
                let last = p.rsplit("::").next().unwrap_or("").to_string();
                if last == *name || last == "*" {
                    let p = if p.starts_with("crate::") || p.starts_with("super::") || p.starts_with("self::")
                    {
                        p
                    } else {
                        format!("self::{p}")
                    };
                    if let Some((b, abs)) = self.absolute(&module, &p) {
                        let abs = if last == "*" {
                            let mut a = abs[..abs.len() - 1].to_vec();
                            a.push(name.clone());
                            a
                        } else {
                            abs
                        };
                        if let Some(target) = self.resolve_module_only(b, &abs)
                            && target != file
                        {
                            next = Some((b, abs));
                            break;
                        }
                    }
                }
            }
            match next {
                Some((b, abs)) => {
                    bin = b;
                    let mut s = abs;
                    s.extend(segs[n + 1..].iter().cloned());
                    segs = s;
                }
                None => return Some(file),
            }
        }
        None
    }

    fn resolve_module_only(&self, bin: bool, segs: &[String]) -> Option<usize> {
        (0..=segs.len()).rev().find_map(|n| {
            self.by_module
                .get(&Module {
                    bin,
                    path: segs[..n].to_vec(),
                })
                .copied()
        })
    }

    /// file -> (file it imports -> the paths that tie them).
    fn arrows(&self) -> BTreeMap<usize, BTreeMap<usize, BTreeSet<String>>> {
        let mut arrows: BTreeMap<usize, BTreeMap<usize, BTreeSet<String>>> = BTreeMap::new();
        for (i, f) in self.files.iter().enumerate() {
            for (public, p) in &f.paths {
                if *public {
                    continue;
                }
                let Some((bin, abs)) = self.absolute(&f.module, p) else {
                    continue;
                };
                let Some(target) = self.resolve(bin, &abs) else {
                    continue;
                };
                if target != i {
                    arrows
                        .entry(i)
                        .or_default()
                        .entry(target)
                        .or_default()
                        .insert(p.clone());
                }
            }
        }
        arrows
    }

    fn name(&self, i: usize) -> String {
        let f = &self.files[i];
        f.file
            .strip_prefix(src_dir())
            .unwrap_or(&f.file)
            .display()
            .to_string()
    }

    fn room(&self, i: usize) -> &str {
        let m = &self.files[i].module;
        match (m.bin, m.path.first()) {
            (true, None) => "main",
            (true, Some(_)) => "cli",
            (false, None) => "lib",
            (false, Some(r)) => r,
        }
    }
}

fn rank(room: &str) -> Option<u32> {
    RANKS.iter().find(|(r, _)| *r == room).map(|&(_, k)| k)
}

#[test]
fn every_room_has_a_rank() {
    let house = House::read();
    let unranked: BTreeSet<_> = (0..house.files.len())
        .map(|i| house.room(i).to_string())
        .filter(|r| rank(r).is_none())
        .collect();
    assert!(unranked.is_empty(), "rooms without a rank in RANKS: {unranked:?}");
}

/// Every arrow from a room to one of the same rank or above.
fn upward_arrows(house: &House) -> Vec<String> {
    let mut upward = Vec::new();
    for (from, targets) in house.arrows() {
        for (to, names) in targets {
            let (a, b) = (house.room(from), house.room(to));
            if a == b {
                continue;
            }
            let (Some(ra), Some(rb)) = (rank(a), rank(b)) else {
                continue;
            };
            if rb >= ra {
                upward.push(format!("{} -> {}: {names:?}", house.name(from), house.name(to)));
            }
        }
    }
    upward
}

#[test]
fn no_room_imports_a_room_above_it() {
    let upward = upward_arrows(&House::read());
    assert!(
        upward.is_empty(),
        "arrows that do not point down:\n{}",
        upward.join("\n")
    );
}

/// Every import cycle between files, each as the arrows that tie it.
fn import_cycles(house: &House) -> Vec<String> {
    let arrows = house.arrows();
    let n = house.files.len();
    // Tarjan's strongly connected components, iteratively.
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut next_index = 0;
    let mut cycles = Vec::new();
    let succ = |v: usize| -> Vec<usize> {
        arrows
            .get(&v)
            .map(|t| t.keys().copied().collect())
            .unwrap_or_default()
    };
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut call: Vec<(usize, Vec<usize>, usize)> = vec![(root, succ(root), 0)];
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some((v, ws, k)) = call.last_mut() {
            let v = *v;
            if let Some(&w) = ws.get(*k) {
                *k += 1;
                if index[w] == usize::MAX {
                    index[w] = next_index;
                    low[w] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    call.push((w, succ(w), 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            call.pop();
            if let Some((parent, _, _)) = call.last() {
                low[*parent] = low[*parent].min(low[v]);
            }
            if low[v] == index[v] {
                let mut component = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w] = false;
                    component.push(w);
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 {
                    let members: BTreeSet<usize> = component.iter().copied().collect();
                    let mut ties = Vec::new();
                    for &a in &members {
                        for (b, names) in arrows.get(&a).into_iter().flatten() {
                            if members.contains(b) {
                                ties.push(format!("  {} -> {}: {names:?}", house.name(a), house.name(*b)));
                            }
                        }
                    }
                    cycles.push(ties.join("\n"));
                }
            }
        }
    }
    cycles
}

#[test]
fn no_import_cycle_between_files() {
    let cycles = import_cycles(&House::read());
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n\n"));
}

#[test]
fn a_new_cycle_or_upward_arrow_is_caught() {
    // The checks themselves, on a small made-up house: a planner file and
    // its neighbour that import each other, one through a re-export of
    // their folder, and a model file that imports the profile loader.
    let file = |path: &str, text: &str| (src_dir().join(path), text.to_string());
    let house = House::of(vec![
        file("lib.rs", "pub mod config;\npub mod model;\npub mod plan;\n"),
        file("config.rs", "pub struct Profile;\n"),
        file("model/mod.rs", "pub mod cost;\n"),
        file("model/cost.rs", "use crate::config::Profile;\npub struct Cost;\n"),
        file("plan/mod.rs", "mod a;\nmod b;\npub use b::Table;\n"),
        file("plan/a.rs", "use crate::plan::Table;\npub struct Search;\n"),
        file(
            "plan/b.rs",
            "pub struct Table;\nfn f() -> super::a::Search { todo!() }\n#[cfg(test)]\nmod tests {\n    use crate::config::Profile;\n}\n",
        ),
    ]);
    let cycles = import_cycles(&house);
    assert_eq!(cycles.len(), 1, "{cycles:?}");
    assert!(cycles[0].contains("plan/a.rs -> plan/b.rs") && cycles[0].contains("plan/b.rs -> plan/a.rs"));
    let upward = upward_arrows(&house);
    assert_eq!(upward.len(), 1, "{upward:?}");
    assert!(upward[0].starts_with("model/cost.rs -> config.rs"), "{upward:?}");
}

#[test]
fn the_reader_sees_arrows() {
    // The check above is only as good as its reader: the planner's core
    // imports the model, through a re-export or a path.
    let house = House::read();
    let arrows = house.arrows();
    let has = |from: &str, to: &str| {
        arrows.iter().any(|(a, t)| {
            house.name(*a).starts_with(from) && t.keys().any(|b| house.name(*b).starts_with(to))
        })
    };
    assert!(has("plan/", "model/"), "no arrow from plan/ to model/ was read");
    assert!(has("cli/", "nodes/"), "no arrow from cli/ to nodes/ was read");
    assert!(
        !house.arrows().is_empty() && house.files.len() > 50,
        "too few files or arrows: the reader is broken"
    );
}
