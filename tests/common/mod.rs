//! What the command-line tests share: running the binary and checking a
//! refusal is one clear line with a non-zero exit and no panic.
#![expect(clippy::expect_used, reason = "test helpers: a failed set-up aborts the test")]

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn slipnav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slipnav"))
        .args(args)
        .output()
        .expect("run slipnav")
}

/// Asserts a clean failure and returns the stderr line.
pub fn fails_cleanly(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "expected failure, stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "not one line: {stderr:?}");
    assert!(stderr.starts_with("slipnav: "), "{stderr}");
    stderr
}

/// A fresh, empty scratch directory for one test of this process.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slipnav-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a scratch directory");
    dir
}
