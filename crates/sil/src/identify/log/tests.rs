use super::*;
use std::io::Write as _;

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ndo-smc-identify-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join(name);
    std::fs::File::create(&f)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    f
}

/// `rows` rows of a log with `header`, values from `value(column, row)`.
fn csv(header: &[&str], rows: usize, value: impl Fn(&str, usize) -> String) -> String {
    let mut s = header.join(",") + "\n";
    for k in 0..rows {
        let row: Vec<String> = header.iter().map(|h| value(h, k)).collect();
        s += &(row.join(",") + "\n");
    }
    s
}

fn plain(column: &str, k: usize) -> String {
    let t = k as f64 * 0.001;
    match column {
        "t_s" => format!("{t}"),
        "tau_r_nm" => format!("{}", 0.1 * k as f64),
        "tau_l_nm" => format!("{}", -0.1 * k as f64),
        "w_r_rad_s" => format!("{}", 2.0 * t),
        "w_l_rad_s" => format!("{}", -3.0 * t),
        _ => "7".into(),
    }
}

#[test]
fn the_sil_trace_header_is_read_by_name_with_extra_columns_ignored() {
    let header = crate::sim::trace::CSV_HEADER;
    let f = write("sil.csv", &csv(&header, 150, plain));
    let log = Log::read(&f).unwrap();
    assert_eq!(log.len(), 150);
    assert_eq!(log.torque[10], [1.0, -1.0]);
    assert_eq!(log.w[100], [0.2, -0.30000000000000004]);
    assert_eq!(log.t[1], 0.001);
}

#[test]
fn a_missing_column_is_named() {
    for missing in LOG_COLUMNS {
        let header: Vec<&str> = LOG_COLUMNS
            .iter()
            .copied()
            .filter(|c| *c != missing)
            .collect();
        let f = write("missing.csv", &csv(&header, 150, plain));
        let e = Log::read(&f).unwrap_err();
        assert!(
            matches!(&e, LogError::MissingColumn { column, .. } if *column == missing),
            "{e}"
        );
        assert!(e.to_string().contains(missing), "{e}");
    }
}

#[test]
fn bad_values_and_time_name_the_line_and_column() {
    let bad = |col: &'static str, text: &'static str| {
        move |c: &str, k: usize| {
            if c == col && k == 7 {
                text.to_string()
            } else {
                plain(c, k)
            }
        }
    };
    let f = write("nan.csv", &csv(&LOG_COLUMNS, 150, bad("w_l_rad_s", "NaN")));
    let e = Log::read(&f).unwrap_err().to_string();
    assert!(e.contains("line 9") && e.contains("w_l_rad_s"), "{e}");
    let f = write("text.csv", &csv(&LOG_COLUMNS, 150, bad("tau_r_nm", "x")));
    let e = Log::read(&f).unwrap_err().to_string();
    assert!(e.contains("line 9") && e.contains("tau_r_nm"), "{e}");
    let f = write("time.csv", &csv(&LOG_COLUMNS, 150, bad("t_s", "0.006")));
    let e = Log::read(&f).unwrap_err();
    assert!(
        matches!(e, LogError::TimeNotIncreasing { line: 9, .. }),
        "{e}"
    );
    let f = write("short.csv", &csv(&LOG_COLUMNS, 20, plain));
    assert!(matches!(
        Log::read(&f),
        Err(LogError::TooShort { rows: 20, .. })
    ));
    let e = Log::read(Path::new("/nonexistent/log.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/log.csv"), "{e}");
}
