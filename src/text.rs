//! Messages on one line: every error reaches a user or a log as one line,
//! whatever a parser or a library put in it.

/// Folds a multi-line message onto one line.
///
/// ```
/// assert_eq!(slipnav::text::one_line("expected `=`\n  at line 3 "), "expected `=` at line 3");
/// ```
pub fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
