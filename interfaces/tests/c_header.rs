//! The checked-in C header is what cbindgen makes of the Rust types, and a C
//! compiler sees the same sizes, alignments and field offsets as Rust.
#![expect(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test helpers: a failed set-up aborts the test"
)]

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
    String::from_utf8(out).expect("header is UTF-8")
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
