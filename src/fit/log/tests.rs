use super::*;

#[test]
#[expect(
    clippy::float_cmp,
    reason = "slip rates are parsed from or copied out of exact decimal text, so they compare exactly"
)]
fn runs_split_by_slip_rate_without_a_run_column() {
    let text = "time_s, slip_rate_per_s, traction_force_n, slip_percent, extra\n\
                0.0,0.01,2.0,10,x\n0.1,0.01,3.0,12,y\n# a comment\n\n0.0,-0.02,1.5,20,z\n0.2,0.01,4.0,15,w\n";
    let log = parse_log(text, "t.csv").unwrap();
    assert_eq!(log.rows, 4);
    assert!(!log.has_run_column);
    assert_eq!(log.runs.len(), 2);
    assert_eq!(log.runs[0].slip_rate_per_s, 0.01);
    assert_eq!(log.runs[0].traction_force_n, [2.0, 3.0, 4.0]);
    assert_eq!(log.runs[1].slip_rate_per_s, -0.02);
    assert_eq!(log.runs[1].slip_percent, [20.0]);
}

#[test]
fn run_column_separates_runs_and_rows_are_put_in_time_order() {
    let text = "run,time_s,slip_rate_per_s,traction_force_n,slip_ratio\n\
                a,0.2,0.05,3,0.3\na,0.1,0.05,2,0.2\nb,0.0,0.05,9,0.9\n";
    let log = parse_log(text, "t.csv").unwrap();
    assert_eq!(log.slip_column, SlipColumn::Ratio);
    assert_eq!(log.runs.len(), 2);
    assert_eq!(log.runs[0].label, "a");
    assert_eq!(log.runs[0].time_s, [0.1, 0.2]);
    assert_eq!(log.runs[0].traction_force_n, [2.0, 3.0]);
    // Ratio 0.2 -> 20 percent.
    assert!((log.runs[0].slip_percent[0] - 20.0).abs() < 1e-12);
    assert_eq!(log.runs[1].label, "b");
}

#[test]
fn bad_logs_name_the_file_line_and_column() {
    let e = parse_log("time_s,slip_rate_per_s,slip_percent\n0,0.01,2\n", "bad.csv").unwrap_err();
    assert!(matches!(
        e,
        LogError::MissingColumn {
            column: "traction_force_n",
            line: 1,
            ..
        }
    ));
    assert!(
        e.to_string()
            .starts_with("bad.csv:1: missing column traction_force_n"),
        "{e}"
    );

    let text = "time_s,slip_rate_per_s,traction_force_n,slip_percent\n0,0.01,2,3\n0.1,0.01,abc,3\n";
    let e = parse_log(text, "bad.csv").unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad.csv:3: column traction_force_n: 'abc' is not a number"
    );

    let text = "time_s,slip_rate_per_s,traction_force_n,slip_percent\n0,0.01,2\n";
    let e = parse_log(text, "bad.csv").unwrap_err();
    assert_eq!(e.to_string(), "bad.csv:2: 3 cells, but the header has 4 columns");

    let text = "time_s,slip_rate_per_s,traction_force_n,slip_percent\n0,0.01,2,NaN\n";
    let e = parse_log(text, "bad.csv").unwrap_err();
    assert!(
        matches!(
            e,
            LogError::NotFinite {
                line: 2,
                column: "slip_percent",
                ..
            }
        ),
        "{e}"
    );

    let e = parse_log("time_s,slip_rate_per_s,traction_force_n\n", "bad.csv").unwrap_err();
    assert!(e.to_string().contains("slip_percent or slip_ratio"), "{e}");
    let text = "time_s,slip_rate_per_s,traction_force_n,slip_percent,slip_ratio\n";
    assert!(matches!(
        parse_log(text, "bad.csv"),
        Err(LogError::AmbiguousSlip { .. })
    ));
    let text = "time_s,time_s,slip_rate_per_s,traction_force_n,slip_percent\n";
    assert!(matches!(
        parse_log(text, "bad.csv"),
        Err(LogError::DuplicateColumn { .. })
    ));
    assert!(matches!(
        parse_log("\n# only\n", "e.csv"),
        Err(LogError::Empty { .. })
    ));
    let text = "time_s,slip_rate_per_s,traction_force_n,slip_percent\n";
    assert!(matches!(parse_log(text, "e.csv"), Err(LogError::NoRows { .. })));
}

#[test]
fn quoted_cells_keep_their_commas_and_quotes_and_whitespace_is_trimmed() {
    let text = "\u{feff}  run ,\"time_s\" ,slip_rate_per_s , traction_force_n,slip_percent,note\r\n\
                \"wheel 1, sand\", 0.0 ,0.01,\" 2.5 \" ,10,\"said \"\"ok\"\", then, left\"\r\n\
                \r\n\
                \"wheel 1, sand\",0.1,0.01,3.5,12,\r\n\
                \x20  # an indented comment, with a comma\r\n\
                plain,0.0,0.01,9,30,\"a\nnote on two lines\"\r\n\
                plain,0.1,0.01,9.5,31,x\r\n";
    let log = parse_log(text, "q.csv").unwrap();
    assert_eq!(log.rows, 4);
    assert!(log.has_run_column);
    assert_eq!(log.runs.len(), 2);
    assert_eq!(log.runs[0].label, "wheel 1, sand");
    assert_eq!(log.runs[0].traction_force_n, [2.5, 3.5]);
    assert_eq!(log.runs[0].slip_percent, [10.0, 12.0]);
    assert_eq!(log.runs[1].label, "plain");
    assert_eq!(log.runs[1].time_s, [0.0, 0.1]);
    // The quoted note spans a line: the next record's line is still right.
    let bad = text.replace("plain,0.1,0.01,9.5,31,x", "plain,0.1,0.01,nine,31,x");
    let e = parse_log(&bad, "q.csv").unwrap_err();
    assert_eq!(
        e.to_string(),
        "q.csv:8: column traction_force_n: 'nine' is not a number"
    );
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "values are parsed from exact decimal text, so they compare exactly"
)]
fn header_names_match_in_any_case_and_order_and_duplicates_are_refused() {
    let text = "SLIP_RATIO,Traction_Force_N,Slip_Rate_Per_S,Time_S\n0.25,4,-0.02,0\n";
    let log = parse_log(text, "h.csv").unwrap();
    assert_eq!(log.slip_column, SlipColumn::Ratio);
    assert_eq!(log.runs[0].slip_rate_per_s, -0.02);
    assert_eq!(log.runs[0].traction_force_n, [4.0]);
    assert_eq!(log.runs[0].slip_percent, [25.0]);
    let e = parse_log(
        "time_s,Time_S,slip_rate_per_s,traction_force_n,slip_percent\n",
        "h.csv",
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "h.csv:1: the header names column Time_S twice");
    let e = parse_log(
        "# made by the rig\n\ntime,slip_rate_per_s,traction_force_n,slip_percent\n",
        "h.csv",
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("h.csv:3: missing column time_s (the header has: time, "),
        "{e}"
    );
    let e = parse_log(
        "time_s,slip_rate_per_s,traction_force_n,\"slip_percent\"\n0,0.01,2,\"\"\n",
        "h.csv",
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "h.csv:2: column slip_percent: '' is not a number");
}

#[test]
fn a_slip_rate_in_the_papers_label_units_is_refused_with_the_hint() {
    // Rate 0.2 /s is fine; 20 on line 4 is the paper's label of it.
    let text = "time_s,slip_rate_per_s,traction_force_n,slip_percent\n\
                0,0.2,1,10\n0.1,0.2,2,12\n0,20,1,10\n";
    let e = parse_log(text, "old.csv").unwrap_err();
    assert!(matches!(e, LogError::SlipRateUnit { line: 4, .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "old.csv:4: column slip_rate_per_s: must be in (-1, 1), got 20 (in 1/s; the paper's labels \
         are percent per second: label 20 is 0.2 /s, so divide the column by 100)"
    );
    // The bound is the profile loader's: open at +-1 /s, so -1 is refused too.
    let e = parse_log(&text.replace(",20,", ",-1,"), "old.csv").unwrap_err();
    assert!(e.to_string().contains("got -1 "), "{e}");
    let ok = parse_log(&text.replace(",20,", ",-0.999,"), "old.csv").unwrap();
    assert_eq!(ok.runs.len(), 2);
}
