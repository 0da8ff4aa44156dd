//! The C spelling of the header's comments. cbindgen copies each Rust doc
//! comment as it is, rustdoc links and Rust paths included; [`c_comments`]
//! rewrites the names in every code span of a comment line into the names
//! a C peer sees: a constant `WIRE_VERSION` becomes `SLIPNAV_WIRE_VERSION`
//! (and a family `REJECT_*` becomes `SLIPNAV_REJECT_*`), a type `PlanHeader`
//! becomes `SlipnavPlanHeader`, a field `PlanHeader::goal_seq` becomes
//! `SlipnavPlanHeader.goal_seq`, and a link to a function `map_checksum`
//! becomes `slipnav_map_checksum()` (slipnav_checksum.h). A link that does
//! not resolve is an error, so the Rust docs keep their links and the C
//! header has no Rust name left.

use std::collections::BTreeSet;

/// The Rust functions the C checksum header provides, as `slipnav_<name>`.
pub const C_FUNCTIONS: [&str; 3] = ["map_checksum", "cell_digest", "map_digest"];

/// Names the header leaves to `#define`s of its own spelling.
const SPECIAL: [(&str, &str); 1] = [("ROLE_NAMES", "SLIPNAV_ROLE_NAME_*")];

struct Names {
    /// `NAME` of every `#define SLIPNAV_NAME`.
    constants: BTreeSet<String>,
    /// `Name` of every `typedef struct SlipnavName`.
    types: BTreeSet<String>,
}

impl Names {
    fn of(header: &str) -> Self {
        let mut constants = BTreeSet::new();
        let mut types = BTreeSet::new();
        for line in header.lines() {
            if let Some(rest) = line.strip_prefix("#define SLIPNAV_") {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                constants.insert(name);
            } else if let Some(rest) = line.strip_prefix("typedef struct Slipnav") {
                let name: String = rest.chars().take_while(|c| c.is_alphanumeric()).collect();
                types.insert(name);
            }
        }
        Self { constants, types }
    }

    /// The C spelling of one code span's text; `link` when it was a
    /// rustdoc link, which must resolve.
    fn span(&self, text: &str, link: bool) -> Result<String, String> {
        if let Some((_, c)) = SPECIAL.iter().find(|(rust, _)| *rust == text) {
            return Ok((*c).to_string());
        }
        let mut out = String::new();
        let mut translated = false;
        let chars: Vec<char> = text.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if !(c.is_alphabetic() || c == '_') {
                out.push(c);
                i += 1;
                continue;
            }
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let ident: String = chars[start..i].iter().collect();
            let rest: String = chars[i..].iter().collect();
            // `Type::field` and `service::NAME`.
            if let Some(after) = rest.strip_prefix("::") {
                let member: String = after
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                let c_name = if self.types.contains(&ident) {
                    format!("Slipnav{ident}.{member}")
                } else if ident == "service" && self.constants.contains(&format!("SERVICE_{member}")) {
                    format!("SLIPNAV_SERVICE_{member}")
                } else {
                    return Err(format!("`{text}`: no C name for {ident}::{member}"));
                };
                out.push_str(&c_name);
                translated = true;
                i += 2 + member.chars().count();
                continue;
            }
            let family = ident.ends_with('_') && self.constants.iter().any(|n| n.starts_with(&ident));
            if self.constants.contains(&ident) || family {
                out.push_str("SLIPNAV_");
                out.push_str(&ident);
                translated = true;
            } else if self.types.contains(&ident) {
                out.push_str("Slipnav");
                out.push_str(&ident);
                translated = true;
            } else if C_FUNCTIONS.contains(&ident.as_str()) && (link || rest.starts_with('(')) {
                out.push_str("slipnav_");
                out.push_str(&ident);
                if !rest.starts_with('(') {
                    out.push_str("()");
                }
                translated = true;
            } else {
                out.push_str(&ident);
            }
        }
        if link && !translated {
            return Err(format!("the link [`{text}`] has no C name"));
        }
        Ok(out)
    }

    fn comment(&self, text: &str) -> Result<String, String> {
        let mut out = String::new();
        let mut rest = text;
        while let Some(open) = rest.find('`') {
            let link = rest[..open].ends_with('[');
            out.push_str(&rest[..open - usize::from(link)]);
            let after = &rest[open + 1..];
            let close = after
                .find('`')
                .ok_or_else(|| format!("an unclosed code span: {text}"))?;
            let span = &after[..close];
            out.push('`');
            out.push_str(&self.span(span, link)?);
            out.push('`');
            rest = &after[close + 1..];
            if link {
                rest = rest
                    .strip_prefix(']')
                    .ok_or_else(|| format!("a link not closed by ]: {text}"))?;
                // A link's target, `(crate::Type)`, is Rust's alone.
                if let Some(target) = rest.strip_prefix('(')
                    && let Some(end) = target.find(')')
                    && target[..end].contains("::")
                {
                    rest = &target[end + 1..];
                }
            }
        }
        out.push_str(rest);
        Ok(out)
    }
}

/// `header` with every comment line's Rust names in their C spelling.
pub fn c_comments(header: &str) -> Result<String, String> {
    let names = Names::of(header);
    let mut out = String::with_capacity(header.len());
    for line in header.split_inclusive('\n') {
        match line.find("// ") {
            Some(at) if line[..at].trim().is_empty() => {
                out.push_str(&line[..at + 3]);
                out.push_str(&names.comment(&line[at + 3..])?);
            }
            _ => out.push_str(line),
        }
    }
    Ok(out)
}
