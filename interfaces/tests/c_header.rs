//! The checked-in C header is what cbindgen makes of the Rust types (its
//! comments' Rust names in their C spelling, `c_names`), it defines every
//! name its comments cite, and a C compiler sees the same sizes,
//! alignments and field offsets as Rust.
#![expect(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test helpers: a failed set-up aborts the test"
)]

mod c_names;

use slipnav_interfaces::LAYOUTS;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn generate_header() -> String {
    let dir = crate_dir();
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    let header = String::from_utf8(out).expect("header is UTF-8");
    c_names::c_comments(&header).expect("every Rust name in the comments has a C name")
}

#[test]
fn checked_in_header_matches_the_rust_types() {
    let generated = generate_header();
    let path = crate_dir().join("include/slipnav.h");
    if std::env::var_os("SLIPNAV_BLESS_HEADER").is_some() {
        std::fs::write(&path, &generated).expect("write header");
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "interfaces/include/slipnav.h is out of date: regenerate it with \
         SLIPNAV_BLESS_HEADER=1 cargo test -p slipnav-interfaces --test c_header"
    );
}

/// The `#define NAME "value"` lines of the header.
fn string_defines(header: &str) -> Vec<(String, String)> {
    header
        .lines()
        .filter_map(|line| {
            let rest = line.strip_prefix("#define ")?;
            let (name, value) = rest.split_once(' ')?;
            let value = value.strip_prefix('"')?.strip_suffix('"')?;
            Some((name.to_string(), value.to_string()))
        })
        .collect()
}

#[test]
fn header_names_the_services_and_type_names_the_rust_side_uses() {
    use slipnav_interfaces::service;
    use slipnav_interfaces::*;
    let header = generate_header();
    let defines = string_defines(&header);
    let value = |name: &str| {
        defines
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| panic!("{name} missing from the header"))
    };
    for (name, rust) in [
        ("SERVICE_DEFAULT_PREFIX", service::DEFAULT_PREFIX),
        ("SERVICE_TERRAIN_MAP", service::TERRAIN_MAP),
        ("SERVICE_ROVER_STATE", service::ROVER_STATE),
        ("SERVICE_ROVER_WHEELS", service::ROVER_WHEELS),
        ("SERVICE_SLIP_ESTIMATE", service::SLIP_ESTIMATE),
        ("SERVICE_PLANNER_GOAL", service::PLANNER_GOAL),
        ("SERVICE_PLANNER_PLAN", service::PLANNER_PLAN),
        ("SERVICE_HEALTH_PREFIX", service::HEALTH_PREFIX),
    ] {
        assert_eq!(value(&format!("SLIPNAV_{name}")), rust, "{name}");
    }
    for (name, rust) in type_names() {
        assert_eq!(value(&format!("SLIPNAV_TYPE_NAME_{name}")), rust, "{name}");
        assert!(
            rust.ends_with(&format!(".v{WIRE_VERSION}")),
            "{rust} lacks the wire version"
        );
    }
}

#[expect(
    unsafe_code,
    reason = "ZeroCopySend::type_name is an unsafe fn; reading it is sound"
)]
fn type_names() -> Vec<(&'static str, &'static str)> {
    use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;
    use slipnav_interfaces::*;
    unsafe {
        vec![
            ("STAMP", <Stamp as ZeroCopySend>::type_name()),
            ("MAP_HEADER", <MapHeader as ZeroCopySend>::type_name()),
            ("ROVER_STATE", <RoverState as ZeroCopySend>::type_name()),
            ("WHEEL_TELEMETRY", <WheelTelemetry as ZeroCopySend>::type_name()),
            ("SLIP_ESTIMATE", <SlipEstimate as ZeroCopySend>::type_name()),
            ("GOAL", <Goal as ZeroCopySend>::type_name()),
            ("WAYPOINT", <Waypoint as ZeroCopySend>::type_name()),
            ("PLAN_HEADER", <PlanHeader as ZeroCopySend>::type_name()),
            ("HEARTBEAT", <Heartbeat as ZeroCopySend>::type_name()),
        ]
    }
}

/// A C program that prints `Type size align` and `Type.field offset size`
/// for every type and field of [`LAYOUTS`], as the C compiler lays them out.
fn c_layout_program() -> String {
    let mut c = String::from(
        "#include <stdio.h>\n#include \"slipnav.h\"\n#define F(t, f) printf(#t \".\" #f \" %zu %zu\\n\", offsetof(Slipnav##t, f), sizeof(((Slipnav##t *)0)->f))\nint main(void) {\n",
    );
    for layout in LAYOUTS {
        let t = layout.name;
        writeln!(
            c,
            "  printf(\"{t} %zu %zu\\n\", sizeof(Slipnav{t}), _Alignof(Slipnav{t}));"
        )
        .unwrap();
        for field in layout.fields {
            writeln!(c, "  F({t}, {});", field.name).unwrap();
        }
    }
    c.push_str("  return 0;\n}\n");
    c
}

fn rust_layout_lines() -> Vec<String> {
    let mut lines = Vec::new();
    for layout in LAYOUTS {
        lines.push(format!("{} {} {}", layout.name, layout.size, layout.align));
        for field in layout.fields {
            lines.push(format!(
                "{}.{} {} {}",
                layout.name, field.name, field.offset, field.size
            ));
        }
    }
    lines
}

fn compile_and_run(dir: &Path, source: &str) -> String {
    let c_file = dir.join("layout.c");
    let exe = dir.join("layout");
    std::fs::write(&c_file, source).unwrap();
    let include = crate_dir().join("include");
    let status = Command::new("cc")
        .args(["-std=c11", "-Wall", "-Werror", "-I"])
        .arg(&include)
        .arg(&c_file)
        .arg("-o")
        .arg(&exe)
        .status()
        .expect("the system C compiler `cc` runs");
    assert!(status.success(), "cc failed on the generated layout program");
    let out = Command::new(&exe).output().expect("layout program runs");
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn c_compiler_sees_the_rust_layout() {
    let dir = std::env::temp_dir().join(format!("slipnav-c-layout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let printed = compile_and_run(&dir, &c_layout_program());
    let c_lines: Vec<&str> = printed.lines().collect();
    let rust_lines = rust_layout_lines();
    assert_eq!(c_lines.len(), rust_lines.len());
    for (c, rust) in c_lines.iter().zip(&rust_lines) {
        assert_eq!(c, rust, "C and Rust disagree");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Compiles `source` against the header in `include`; true when `cc` accepts it.
fn compiles(dir: &Path, include: &Path, source: &str) -> (bool, String) {
    let c_file = dir.join("peer.c");
    std::fs::write(&c_file, source).unwrap();
    let out = Command::new("cc")
        .args(["-std=c11", "-fsyntax-only", "-I"])
        .arg(include)
        .arg(&c_file)
        .output()
        .expect("the system C compiler `cc` runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn a_peer_whose_compiler_lays_a_type_out_otherwise_does_not_compile() {
    let dir = std::env::temp_dir().join(format!("slipnav-c-wrong-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let include = crate_dir().join("include");
    let (ok, stderr) = compiles(
        &dir,
        &include,
        "#include \"slipnav.h\"\nint main(void) { return 0; }\n",
    );
    assert!(ok, "the header as shipped compiles: {stderr}");
    // Another packing: every size or alignment assertion that it breaks fires.
    let packed =
        "#pragma pack(push, 4)\n#include \"slipnav.h\"\n#pragma pack(pop)\nint main(void) { return 0; }\n";
    let (ok, stderr) = compiles(&dir, &include, packed);
    assert!(!ok, "a packed layout must not compile");
    assert!(stderr.contains("wrong alignment"), "{stderr}");
    // A header edited by hand (one field widened): its size assertion fires.
    let header = std::fs::read_to_string(include.join("slipnav.h")).unwrap();
    let widened = header.replacen("uint32_t waypoint_count;", "uint64_t waypoint_count;", 1);
    assert_ne!(widened, header, "the header has a waypoint_count field");
    let edited = dir.join("edited");
    std::fs::create_dir_all(&edited).unwrap();
    std::fs::write(edited.join("slipnav.h"), widened).unwrap();
    let (ok, stderr) = compiles(
        &dir,
        &edited,
        "#include \"slipnav.h\"\nint main(void) { return 0; }\n",
    );
    assert!(!ok, "a widened field must not compile");
    assert!(stderr.contains("SlipnavPlanHeader: wrong size"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn header_gives_every_service_qos_the_rust_side_opens_with() {
    let header = generate_header();
    for name in [
        "QOS_MAP_BUFFER",
        "QOS_PLAN_BUFFER",
        "QOS_PLAN_MAX_SUBSCRIBERS",
        "QOS_WHEELS_HISTORY",
        "QOS_HEALTH_MAX_PUBLISHERS",
        "QOS_EVENT_MAX_LISTENERS",
        "SIZE_PLAN_HEADER",
    ] {
        assert!(
            header
                .lines()
                .any(|l| l.starts_with(&format!("#define SLIPNAV_{name} "))),
            "SLIPNAV_{name} missing from the header"
        );
    }
    assert!(
        header.contains("_Static_assert"),
        "no static assertions in the header"
    );
}

/// The comment text of the header's `//` lines.
fn comment_lines(header: &str) -> Vec<&str> {
    header
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("//"))
        .collect()
}

/// Identifiers in `text` that start with `prefix` (a `*` family excluded).
fn cited<'a>(text: &'a str, prefix: &str) -> Vec<&'a str> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find(prefix) {
        let tail = &rest[at..];
        let end = tail
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(tail.len());
        let name = &tail[..end];
        let before_ok = at == 0 || !rest[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_');
        if before_ok && !tail[end..].starts_with('*') && !name.ends_with('_') {
            out.push(name);
        }
        rest = &tail[end..];
    }
    out
}

#[test]
fn every_name_a_comment_cites_is_defined_and_spelled_for_c() {
    let header = std::fs::read_to_string(crate_dir().join("include/slipnav.h")).unwrap();
    let checksum = std::fs::read_to_string(crate_dir().join("include/slipnav_checksum.h")).unwrap();
    let defined = |name: &str| {
        header.lines().any(|l| {
            l.strip_prefix("#define ")
                .is_some_and(|r| r.split_whitespace().next() == Some(name))
        })
    };
    for line in comment_lines(&header) {
        assert!(
            !line.contains("[`") && !line.contains("::"),
            "a Rust name in: {line}"
        );
        for name in cited(line, "SLIPNAV_") {
            assert!(defined(name), "{name} is cited but not defined: {line}");
        }
        for name in cited(line, "Slipnav") {
            assert!(
                header.contains(&format!("typedef struct {name} {{")),
                "{name} is cited but no type: {line}"
            );
        }
        for name in cited(line, "slipnav_") {
            assert!(
                checksum.contains(&format!("static inline uint64_t {name}(")),
                "{name} is cited but not in slipnav_checksum.h: {line}"
            );
        }
    }
    for name in [
        "SLIPNAV_NO_SIM_TIME",
        "SLIPNAV_REFUSED_GOAL_NONE",
        "SLIPNAV_ALIGN_PLAN_HEADER",
    ] {
        assert!(defined(name), "{name}");
    }
    // Every function the comments may cite is there.
    for name in c_names::C_FUNCTIONS {
        assert!(checksum.contains(&format!("slipnav_{name}(")), "{name}");
    }
}

#[test]
fn the_role_names_and_health_services_are_the_rust_side_s() {
    use slipnav_interfaces::*;
    let header = generate_header();
    let defines = string_defines(&header);
    let value = |name: &str| {
        defines
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| panic!("{name} missing from the header"))
    };
    for (name, role) in [
        ("MAP_PRODUCER", ROLE_MAP_PRODUCER),
        ("PLANNER", ROLE_PLANNER),
        ("ESTIMATOR", ROLE_ESTIMATOR),
        ("SIM_ROVER", ROLE_SIM_ROVER),
        ("LAUNCHER", ROLE_LAUNCHER),
    ] {
        let rust = ROLE_NAMES[role as usize];
        assert_eq!(value(&format!("SLIPNAV_ROLE_NAME_{name}")), rust);
        assert_eq!(
            value(&format!("SLIPNAV_SERVICE_HEALTH_{name}")),
            format!("{}{rust}", service::HEALTH_PREFIX)
        );
    }
}

#[test]
fn the_static_assertions_and_their_macros_sit_inside_the_include_guard() {
    let header = generate_header();
    let lines: Vec<&str> = header.lines().collect();
    let at = |want: &str| lines.iter().position(|l| l.starts_with(want));
    let open = at("#ifndef SLIPNAV_H").expect("an include guard");
    assert_eq!(lines.get(open + 1), Some(&"#define SLIPNAV_H"));
    let close = lines
        .iter()
        .rposition(|l| l.starts_with("#endif  /* SLIPNAV_H */"))
        .expect("the guard's end");
    assert!(
        lines[close + 1..].iter().all(|l| l.trim().is_empty()),
        "text after the guard"
    );
    let include = at("#include").unwrap();
    assert!(open < include, "includes outside the guard");
    for (i, line) in lines.iter().enumerate() {
        if line.contains("SLIPNAV_STATIC_ASSERT") || line.contains("SLIPNAV_ALIGNOF") {
            assert!(open < i && i < close, "line {i} outside the guard: {line}");
        }
    }
    // Included twice, it compiles (no redefinition, no second assertion).
    let dir = std::env::temp_dir().join(format!("slipnav-c-twice-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (ok, stderr) = compiles(
        &dir,
        &crate_dir().join("include"),
        "#include \"slipnav.h\"\n#include \"slipnav.h\"\n#include \"slipnav_checksum.h\"\n#include \"slipnav_checksum.h\"\nint main(void) { return 0; }\n",
    );
    assert!(ok, "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Elevations with the bit patterns a checksum must not lose: signed
/// zeros, a NaN with a payload, infinities, a subnormal, ordinary values.
const ODD_BITS: [u32; 8] = [
    0x0000_0000,
    0x8000_0000,
    0x7fc0_1234,
    0x7f80_0000,
    0xff80_0000,
    0x0000_0001,
    0x3f80_0000,
    0xc2f6_e979,
];

#[test]
fn the_c_checksum_and_digest_are_the_rust_ones() {
    use slipnav_interfaces::{MAP_KIND_PATCH, MapHeader, cell_digest, map_checksum, map_digest};
    let z: Vec<f32> = ODD_BITS.iter().map(|&b| f32::from_bits(b)).collect();
    let headers = [
        MapHeader {
            kind: MAP_KIND_PATCH,
            origin_row: 3,
            origin_col: 4,
            rows: 2,
            cols: 4,
            map_rows: 4000,
            map_cols: 70_000,
            ..MapHeader::default()
        },
        MapHeader {
            rows: 2,
            cols: 4,
            map_rows: 2,
            map_cols: 4,
            ..MapHeader::default()
        },
    ];
    let mut c = String::from(
        "#include <inttypes.h>\n#include <stdio.h>\n#include <string.h>\n#include \"slipnav_checksum.h\"\nint main(void) {\n",
    );
    let bits: Vec<String> = ODD_BITS.iter().map(|b| format!("0x{b:08x}u")).collect();
    writeln!(
        c,
        "  const uint32_t bits[8] = {{{}}};\n  float z[8];",
        bits.join(", ")
    )
    .unwrap();
    c.push_str("  memcpy(z, bits, sizeof z);\n  SlipnavMapHeader h;\n");
    let mut want = Vec::new();
    for h in &headers {
        writeln!(
            c,
            "  memset(&h, 0, sizeof h); h.kind = {}; h.origin_row = {}; h.origin_col = {}; h.rows = {}; h.cols = {}; h.map_rows = {}; h.map_cols = {};",
            h.kind, h.origin_row, h.origin_col, h.rows, h.cols, h.map_rows, h.map_cols
        )
        .unwrap();
        c.push_str("  printf(\"%016\" PRIx64 \"\\n\", slipnav_map_checksum(&h, z, 8));\n");
        want.push(format!("{:016x}", map_checksum(h, z.iter().copied())));
    }
    for (index, i) in [(0u64, 0usize), (7, 2), (1 << 33, 3), (u64::MAX, 7)] {
        writeln!(
            c,
            "  printf(\"%016\" PRIx64 \"\\n\", slipnav_cell_digest({index}ull, z[{i}]));"
        )
        .unwrap();
        want.push(format!("{:016x}", cell_digest(index, z[i])));
    }
    c.push_str("  printf(\"%016\" PRIx64 \"\\n\", slipnav_map_digest(z, 8));\n  return 0;\n}\n");
    want.push(format!("{:016x}", map_digest(z.iter().copied())));
    let dir = std::env::temp_dir().join(format!("slipnav-c-checksum-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let printed = compile_and_run(&dir, &c);
    let got: Vec<&str> = printed.lines().collect();
    assert_eq!(got, want, "C and Rust disagree");
    std::fs::remove_dir_all(&dir).unwrap();
}
