//! CSV files: exact header, round-trip numbers, and the incomplete-file protocol.

mod common;

use common::{names, temp_dir};
use ergon_output::{write_csv, CsvSink, OutputError, Table};

fn columns() -> Vec<String> {
    ["t", "q", "q'", "E = T + V", "say \"hi\""]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

const ROWS: [[f64; 5]; 4] = [
    [0.0, 1.57, -0.0001, 0.1, -3.0],
    [0.01, 1.0 / 3.0, 1e-5, 1e300, f64::MIN_POSITIVE / 8.0],
    [0.02, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0],
    [
        0.03,
        std::f64::consts::PI,
        123456789.125,
        1152921504606846976.0,
        5e-324,
    ],
];

#[test]
fn header_is_exact_and_numbers_round_trip_bit_for_bit() {
    let dir = temp_dir("csv-roundtrip");
    let path = dir.join("out.csv");
    let mut sink = CsvSink::create(&path, &columns()).unwrap();
    for row in &ROWS {
        sink.push(row).unwrap();
    }
    assert!(!path.exists(), "target must not exist before finish");
    sink.finish().unwrap();

    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(r#"t,q,q',E = T + V,"say ""hi""""#),
        "header"
    );
    assert_eq!(lines.next(), Some("0.0,1.57,-0.0001,0.1,-3.0"));
    assert_eq!(lines.nth(1), Some("0.02,NaN,inf,-inf,-0.0"));

    let mut reader = csv::Reader::from_path(&path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, columns());
    let mut count = 0;
    for (record, row) in reader.records().zip(&ROWS) {
        let record = record.unwrap();
        for (field, &x) in record.iter().zip(row) {
            let y: f64 = field.parse().unwrap();
            assert_eq!(y.to_bits(), x.to_bits(), "{field} vs {x:?}");
        }
        count += 1;
    }
    assert_eq!(count, ROWS.len());
    assert_eq!(names(&dir), vec!["out.csv"], "no temporary left behind");
}

#[test]
fn unfinished_file_stays_hidden_then_carries_the_incomplete_marker() {
    let dir = temp_dir("csv-incomplete");
    let path = dir.join("run.csv");
    let mut sink = CsvSink::create(&path, &columns()).unwrap();
    sink.push(&ROWS[0]).unwrap();
    sink.push(&ROWS[1]).unwrap();
    let during = names(&dir);
    assert_eq!(during.len(), 1);
    assert_ne!(
        during[0], "run.csv",
        "only a temporary exists while writing"
    );
    assert!(during[0].starts_with('.'), "{during:?}");

    sink.finish_incomplete("step size underflow at t = 0.015\nstopped")
        .unwrap();
    assert_eq!(names(&dir), vec!["run.csv"]);
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "header, two rows, marker: {text}");
    assert_eq!(lines[1], "0.0,1.57,-0.0001,0.1,-3.0");
    assert_eq!(
        lines[3],
        "# incomplete: step size underflow at t = 0.015 stopped"
    );
}

#[test]
fn dropped_sink_keeps_its_rows_and_is_marked_incomplete() {
    let dir = temp_dir("csv-dropped");
    let path = dir.join("dropped.csv");
    {
        let mut sink = CsvSink::create(&path, &columns()).unwrap();
        sink.push(&ROWS[0]).unwrap();
    }
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.lines().nth(1) == Some("0.0,1.57,-0.0001,0.1,-3.0"));
    assert!(text.lines().last().unwrap().starts_with("# incomplete: "));
}

#[test]
fn wrong_row_length_and_bad_paths_are_errors() {
    let dir = temp_dir("csv-errors");
    let path = dir.join("short.csv");
    let mut sink = CsvSink::create(&path, &columns()).unwrap();
    assert!(matches!(
        sink.push(&[1.0, 2.0]),
        Err(OutputError::RowLength {
            expected: 5,
            got: 2
        })
    ));
    sink.finish().unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap().lines().count(), 1);

    let missing = dir.join("no-such-dir").join("x.csv");
    match CsvSink::create(&missing, &columns()) {
        Err(OutputError::Io { path, .. }) => assert!(path.starts_with(dir.join("no-such-dir"))),
        other => panic!("expected an io error, got {other:?}"),
    }
}

#[test]
fn write_csv_writes_a_whole_table() {
    let dir = temp_dir("csv-table");
    let path = dir.join("table.csv");
    let mut t = Table::new("x", ["t", "x"]);
    t.push(&[0.0, 0.5]);
    t.push(&[0.1, -0.25]);
    write_csv(&path, &t).unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "t,x\n0.0,0.5\n0.1,-0.25\n"
    );
}
