//! Single-wheel test-bed logs (paper section 3.3) as CSV text (RFC 4180,
//! read with the `csv` crate): a header row naming the columns, then one
//! sample a row. Required columns `time_s`, `slip_rate_per_s`,
//! `traction_force_n`, and one of `slip_percent` or `slip_ratio`
//! (converted to percent, the unit the curves are fitted in); an optional
//! `run` column separates runs. Other columns are ignored. Header names
//! match in any letter case, in any order; cells may be quoted (a quoted
//! cell can hold commas and quotes) and surrounding whitespace is trimmed.
//! Blank lines and lines starting with `#` are skipped, and a UTF-8 byte
//! order mark is dropped.
//!
//! `slip_rate_per_s` is in 1/s, the unit of a profile's `slip-rate-per-s`,
//! and must lie in the profile loader's bound
//! (`model::bounds::SLIP_RATE_PER_S`, |rate| < 1 /s): a run at rate `q`
//! lasts `1/q` s, so at 1 /s or more a 10 Hz log holds at most ten samples
//! a run. A larger value is read as one of the paper's labels (percent per
//! second, MODEL.md section 6) and refused with the hint to divide by 100.
//!
//! Runs: with a `run` column, the rows of one run label and one slip rate;
//! without it, one run per distinct slip rate, in file order. Each run is
//! put in time order. Parsing is pure: the caller reads the file and names
//! it (`origin`) for the errors, which carry the line and column.

use super::entry_or_push;
use crate::model::bounds::SLIP_RATE_PER_S;
use csv::StringRecord;
use thiserror::Error;

/// Why a log cannot be read.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LogError {
    /// No header row.
    #[error("{origin}: the log is empty (no header row)")]
    Empty {
        /// Where the log came from (a path or a name).
        origin: String,
    },
    /// A required column is absent.
    #[error("{origin}:{line}: missing column {column} (the header has: {header})")]
    MissingColumn {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
        /// The column.
        column: &'static str,
        /// The header row as read.
        header: String,
    },
    /// A column named twice.
    #[error("{origin}:{line}: the header names column {column} twice")]
    DuplicateColumn {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
        /// The column.
        column: String,
    },
    /// Slip given both in percent and as a ratio.
    #[error("{origin}:{line}: both slip_percent and slip_ratio are present; keep one")]
    AmbiguousSlip {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
    },
    /// A row with another number of cells than the header.
    #[error("{origin}:{line}: {found} cells, but the header has {expected} columns")]
    CellCount {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
        /// Columns of the header.
        expected: usize,
        /// Cells of the row.
        found: usize,
    },
    /// A cell that is not a number.
    #[error("{origin}:{line}: column {column}: '{cell}' is not a number")]
    NotANumber {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
        /// The column.
        column: &'static str,
        /// The cell as written.
        cell: String,
    },
    /// A cell that is not a finite number.
    #[error("{origin}:{line}: column {column}: '{cell}' is not a finite number")]
    NotFinite {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
        /// The column.
        column: &'static str,
        /// The cell as written.
        cell: String,
    },
    /// A slip rate outside `model::bounds::SLIP_RATE_PER_S`, the bound the
    /// profile loader applies: most likely a paper label (percent per
    /// second) written where 1/s belongs.
    #[error(
        "{origin}:{line}: column slip_rate_per_s: {reason} (in 1/s; the paper's labels are percent per second: \
         label {value} is {per_s} /s, so divide the column by 100)",
        per_s = value / 100.0
    )]
    SlipRateUnit {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
        /// The value as read.
        value: f64,
        /// Why the bound refuses it.
        reason: String,
    },
    /// Text that is not CSV.
    #[error("{origin}:{line}: not CSV: {reason}")]
    Csv {
        /// Where the log came from (a path or a name).
        origin: String,
        /// The 1-based line of the file.
        line: usize,
        /// What the CSV reader said.
        reason: String,
    },
    /// A header but no data.
    #[error("{origin}: the log has a header but no data rows")]
    NoRows {
        /// Where the log came from (a path or a name).
        origin: String,
    },
}

/// The unit the log gave slip in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipColumn {
    /// `slip_percent`.
    Percent,
    /// `slip_ratio`.
    Ratio,
}

/// One run of the test bed at one slip rate, in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The `run` cell, or empty when the log has no `run` column.
    pub label: String,
    /// The run's commanded slip rate, 1/s.
    pub slip_rate_per_s: f64,
    /// Sample times, seconds.
    pub time_s: Vec<f64>,
    /// Traction force of each sample, N.
    pub traction_force_n: Vec<f64>,
    /// Slip of each sample, percent.
    pub slip_percent: Vec<f64>,
}

/// A parsed log.
#[derive(Debug, Clone, PartialEq)]
pub struct TestBedLog {
    /// The runs, in order of first appearance.
    pub runs: Vec<Run>,
    /// Data rows read.
    pub rows: usize,
    /// The unit slip was given in.
    pub slip_column: SlipColumn,
    /// Whether the log had a `run` column.
    pub has_run_column: bool,
}

const TIME: &str = "time_s";
const RATE: &str = "slip_rate_per_s";
const FORCE: &str = "traction_force_n";
const SLIP_PERCENT: &str = "slip_percent";
const SLIP_RATIO: &str = "slip_ratio";
const RUN: &str = "run";

/// The records that carry content, each with the line it starts on
/// (from 1): blank records and indented `#` comments are left out (lines
/// that start with `#` never reach here).
fn content_records(
    text: &str,
    origin: &str,
) -> impl Iterator<Item = Result<(usize, StringRecord), LogError>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // The reader's own line count leaves out blank and comment lines, so
    // lines are counted here: a record's position is where the reader
    // started looking for it, before the blank and comment lines it skips.
    let newlines: Vec<usize> = text.match_indices('\n').map(|(at, _)| at).collect();
    let line_at = move |byte: u64| {
        let at = usize::try_from(byte).unwrap_or(usize::MAX);
        let skipped = text
            .get(at..)
            .unwrap_or_default()
            .split('\n')
            .take_while(|l| {
                let l = l.strip_suffix('\r').unwrap_or(l);
                l.is_empty() || l.starts_with('#')
            })
            .count();
        newlines.partition_point(|&n| n < at) + 1 + skipped
    };
    let reader = csv::ReaderBuilder::new()
        .has_headers(false)
        // Rows of the wrong length get this module's error, which names both counts.
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let origin = origin.to_string();
    reader.into_records().filter_map(move |record| {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                return Some(Err(LogError::Csv {
                    origin: origin.clone(),
                    line: e.position().map_or(0, |p| line_at(p.byte())),
                    reason: crate::text::one_line(&e.to_string()),
                }));
            }
        };
        let blank = record.iter().all(str::is_empty);
        let comment = record.get(0).is_some_and(|first| first.starts_with('#'));
        if blank || comment {
            return None;
        }
        let line = record.position().map_or(0, |p| line_at(p.byte()));
        Some(Ok((line, record)))
    })
}

fn number(origin: &str, line: usize, column: &'static str, cell: &str) -> Result<f64, LogError> {
    let value: f64 = cell.parse().map_err(|_| LogError::NotANumber {
        origin: origin.to_string(),
        line,
        column,
        cell: cell.to_string(),
    })?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LogError::NotFinite {
            origin: origin.to_string(),
            line,
            column,
            cell: cell.to_string(),
        })
    }
}

/// Parses log text; `origin` (the file name) prefixes every error.
///
/// ```rust
/// use slipnav::fit::{LogError, parse_log};
///
/// let text = "time_s,slip_rate_per_s,traction_force_n,slip_percent\n\
///             0.0,0.05,2.0,10\n0.1,0.05,3.0,12\n0.0,-0.05,1.5,60\n";
/// let log = parse_log(text, "bed.csv")?;
/// assert_eq!(log.rows, 3);
/// // Without a run column, one run per slip rate.
/// assert_eq!(log.runs.len(), 2);
/// assert_eq!(log.runs[0].traction_force_n, [2.0, 3.0]);
/// // Errors name the file, the line and the column.
/// let bad = parse_log(&text.replace("3.0", "abc"), "bed.csv").unwrap_err();
/// assert_eq!(bad.to_string(), "bed.csv:3: column traction_force_n: 'abc' is not a number");
/// # Ok::<(), LogError>(())
/// ```
pub fn parse_log(text: &str, origin: &str) -> Result<TestBedLog, LogError> {
    let mut records = content_records(text, origin);
    let Some(first) = records.next() else {
        return Err(LogError::Empty {
            origin: origin.to_string(),
        });
    };
    let (header_line, header) = first?;
    // Names as written, for messages; matched in lower case.
    let shown: Vec<&str> = header.iter().collect();
    let names: Vec<String> = shown.iter().map(|n| n.to_ascii_lowercase()).collect();
    for (i, name) in names.iter().enumerate() {
        if names[..i].contains(name) {
            return Err(LogError::DuplicateColumn {
                origin: origin.to_string(),
                line: header_line,
                column: shown[i].to_string(),
            });
        }
    }
    let find = |column: &str| names.iter().position(|n| n == column);
    let require = |column: &'static str| {
        find(column).ok_or_else(|| LogError::MissingColumn {
            origin: origin.to_string(),
            line: header_line,
            column,
            header: shown.join(", "),
        })
    };
    let time = require(TIME)?;
    let rate = require(RATE)?;
    let force = require(FORCE)?;
    let (slip, slip_name, slip_column) = match (find(SLIP_PERCENT), find(SLIP_RATIO)) {
        (Some(_), Some(_)) => {
            return Err(LogError::AmbiguousSlip {
                origin: origin.to_string(),
                line: header_line,
            });
        }
        (Some(i), None) => (i, SLIP_PERCENT, SlipColumn::Percent),
        (None, Some(i)) => (i, SLIP_RATIO, SlipColumn::Ratio),
        (None, None) => {
            require("slip_percent or slip_ratio").map(|i| (i, SLIP_PERCENT, SlipColumn::Percent))?
        }
    };
    let run = find(RUN);

    let mut runs: Vec<Run> = Vec::new();
    let mut rows = 0usize;
    for record in records {
        let (line, cells) = record?;
        if cells.len() != names.len() {
            return Err(LogError::CellCount {
                origin: origin.to_string(),
                line,
                expected: names.len(),
                found: cells.len(),
            });
        }
        // The length was checked, so every index is in range.
        let cell = |i: usize| cells.get(i).unwrap_or_default();
        let t = number(origin, line, TIME, cell(time))?;
        let r = number(origin, line, RATE, cell(rate))?;
        SLIP_RATE_PER_S
            .check(r)
            .map_err(|reason| LogError::SlipRateUnit {
                origin: origin.to_string(),
                line,
                value: r,
                reason,
            })?;
        let f = number(origin, line, FORCE, cell(force))?;
        let s = number(origin, line, slip_name, cell(slip))?;
        let s = match slip_column {
            SlipColumn::Percent => s,
            SlipColumn::Ratio => s * 100.0,
        };
        let label = run.map_or("", cell);
        let target = entry_or_push(
            &mut runs,
            |x| x.label == label && x.slip_rate_per_s.total_cmp(&r).is_eq(),
            || Run {
                label: label.to_string(),
                slip_rate_per_s: r,
                time_s: Vec::new(),
                traction_force_n: Vec::new(),
                slip_percent: Vec::new(),
            },
        );
        target.time_s.push(t);
        target.traction_force_n.push(f);
        target.slip_percent.push(s);
        rows += 1;
    }
    if rows == 0 {
        return Err(LogError::NoRows {
            origin: origin.to_string(),
        });
    }
    for r in &mut runs {
        sort_by_time(r);
    }
    Ok(TestBedLog {
        runs,
        rows,
        slip_column,
        has_run_column: run.is_some(),
    })
}

/// Puts a run in time order (stable, so equal times keep file order).
fn sort_by_time(run: &mut Run) {
    if run.time_s.windows(2).all(|w| w[0] <= w[1]) {
        return;
    }
    let mut order: Vec<usize> = (0..run.time_s.len()).collect();
    order.sort_by(|&a, &b| run.time_s[a].total_cmp(&run.time_s[b]));
    let pick = |v: &[f64]| order.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    run.time_s = pick(&run.time_s);
    run.traction_force_n = pick(&run.traction_force_n);
    run.slip_percent = pick(&run.slip_percent);
}

#[cfg(test)]
mod tests;
