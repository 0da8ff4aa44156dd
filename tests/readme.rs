//! README's embedding example is the doc example of `plan_on_dem`, which
//! `cargo test --doc` runs: the two must not drift apart.
#![expect(clippy::expect_used, reason = "test: a missing file aborts the test")]

use std::path::Path;

fn read(relative: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)).expect("read a file")
}

/// The lines of the first code block of `markdown` that opens with `fence`.
fn code_block(markdown: &str, fence: &str) -> Vec<String> {
    markdown
        .lines()
        .skip_while(|l| l.trim() != fence)
        .skip(1)
        .take_while(|l| l.trim() != "```")
        .map(str::to_string)
        .collect()
}

#[test]
fn readme_embedding_example_is_the_tested_doc_example() {
    let readme = code_block(&read("README.md"), "```rust");
    let source = read("src/plan/offline.rs");
    let doc: String = source
        .lines()
        .skip_while(|l| !l.starts_with("/// Plans from `start` to `goal` over the edge costs"))
        .take_while(|l| l.starts_with("///"))
        .map(|l| l.strip_prefix("/// ").unwrap_or(l.trim_start_matches("///")))
        .collect::<Vec<_>>()
        .join("\n");
    let example: Vec<String> = code_block(&doc, "```")
        .into_iter()
        .filter(|l| !l.starts_with("# "))
        .collect();
    assert!(
        example.len() > 5,
        "no doc example found on plan_on_dem: {example:?}"
    );
    assert_eq!(
        readme, example,
        "README's example differs from plan_on_dem's doc example"
    );
}
