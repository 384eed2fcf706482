//! The 1973 card decks end to end: `ergon run DECK` against the independent reference
//! solutions in tests/reference/decks/ (made by bench/reference/decks.py), `ergon convert`
//! against the deck's own run, the printed listing, and the exit codes of the bad decks.
//!
//! Agreement is measured as the largest absolute difference over every value of every
//! row: the deck problems are O(1), so 1e-7 absolute is what the acceptance asks for.

mod common;

use std::path::{Path, PathBuf};

use common::{decks_in, ergon, root, run_to_csv, scratch, stderr, stdout};

/// Tight tolerances of the acceptance: `--rtol 1e-10 --atol 1e-12` must agree to this.
const TIGHT: f64 = 1e-7;
/// The thesis decks with their own error settings (REL 1e-4 and 1e-3) must agree to this.
const DECK_SETTINGS: f64 = 1e-3;
/// A converted model must reproduce the deck's own run to this.
const CONVERTED: f64 = 1e-12;

/// A CSV file as (header, rows); a `#` line (an incomplete run) is an error.
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .ok_or_else(|| format!("{}: empty", path.display()))?
        .split(',')
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, l) in lines.enumerate() {
        if l.starts_with('#') {
            return Err(format!("{}: {l}", path.display()));
        }
        let row = l
            .split(',')
            .map(|x| x.parse::<f64>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| format!("{} line {}: {e}", path.display(), i + 2))?;
        rows.push(row);
    }
    Ok((header, rows))
}

/// The largest |a - b| over all values, with the row and column where it occurs. A NaN on
/// either side counts as infinitely far.
fn max_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, usize, usize) {
    let mut worst = (0.0, 0, 0);
    for (i, (ra, rb)) in a.iter().zip(b).enumerate() {
        for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
            let d = (x - y).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d > worst.0 {
                worst = (d, i, j);
            }
        }
    }
    worst
}

/// Every good deck (tests/decks/*.deck), by name, sorted.
fn good_decks() -> Vec<String> {
    decks_in("tests/decks", 9)
}

fn reference(name: &str) -> PathBuf {
    root().join(format!("tests/reference/decks/{name}.csv"))
}

/// Runs `ergon run tests/decks/NAME.deck -q -o OUT extra...` and reads the CSV.
fn run_deck(
    name: &str,
    extra: &[&str],
    out: &Path,
) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let deck = format!("tests/decks/{name}.deck");
    let o = run_to_csv(&deck, out, extra);
    if !o.status.success() {
        return Err(format!(
            "ergon {} exited {:?}:\n{}",
            [
                &["run", &deck, "-q", "-o", &out.display().to_string()][..],
                extra
            ]
            .concat()
            .join(" "),
            o.status,
            stderr(&o)
        ));
    }
    read_csv(out)
}

/// Compares a deck run against its reference CSV; Ok(max difference) or a description.
fn against_reference(name: &str, extra: &[&str], tol: f64) -> Result<f64, String> {
    let dir = scratch(&format!("ref-{name}"));
    let (header, rows) = run_deck(name, extra, &dir.join("out.csv"))?;
    let (ref_header, ref_rows) = read_csv(&reference(name))?;
    if header != ref_header {
        return Err(format!("header {header:?}, reference {ref_header:?}"));
    }
    if rows.len() != ref_rows.len() {
        return Err(format!("{} rows, reference {}", rows.len(), ref_rows.len()));
    }
    if let Some(i) = (0..rows.len()).find(|&i| rows[i].len() != ref_rows[i].len()) {
        return Err(format!("row {i} has {} values", rows[i].len()));
    }
    let (d, i, j) = max_difference(&rows, &ref_rows);
    if d <= tol {
        Ok(d)
    } else {
        Err(format!(
            "max |ergon - reference| = {d:e} > {tol:e} at t = {} in column {}: {} vs {}",
            ref_rows[i][0], ref_header[j], rows[i][j], ref_rows[i][j]
        ))
    }
}

#[test]
fn every_good_deck_has_a_reference_solution() {
    let missing: Vec<String> = good_decks()
        .into_iter()
        .filter(|n| !reference(n).exists())
        .collect();
    assert!(
        missing.is_empty(),
        "no tests/reference/decks/NAME.csv for {missing:?}: run bench/reference/decks.py"
    );
}

#[test]
fn decks_agree_with_the_reference_at_tight_tolerances() {
    let mut failures = Vec::new();
    for name in good_decks().iter().filter(|n| reference(n).exists()) {
        match against_reference(name, &["--rtol", "1e-10", "--atol", "1e-12"], TIGHT) {
            Ok(d) => eprintln!("{name}: max difference {d:.3e}"),
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn thesis_decks_agree_with_the_reference_at_their_own_settings() {
    let mut failures = Vec::new();
    for name in ["thesis1", "thesis2"] {
        match against_reference(name, &[], DECK_SETTINGS) {
            Ok(d) => eprintln!("{name}: max difference {d:.3e}"),
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `ergon convert DECK` gives a model whose run reproduces the deck's run: same rows, same
/// numbers. Columns are matched by position once their names are seen to correspond: the
/// deck CSV starts with `T`, the model CSV with `t`, and the outputs keep the deck's names.
#[test]
fn converted_decks_run_like_the_decks() {
    let mut failures = Vec::new();
    for name in good_decks() {
        let dir = scratch(&format!("convert-{name}"));
        let model = dir.join("M.erg");
        let deck = format!("tests/decks/{name}.deck");
        let o = ergon(&["convert", &deck, "-o", model.to_str().unwrap()]);
        if !o.status.success() {
            failures.push(format!(
                "{name}: convert exited {:?}: {}",
                o.status,
                stderr(&o)
            ));
            continue;
        }
        let direct = run_deck(&name, &[], &dir.join("A.csv"));
        let b = dir.join("B.csv");
        let o = run_to_csv(model.to_str().unwrap(), &b, &[]);
        if !o.status.success() {
            failures.push(format!(
                "{name}: run of the model exited {:?}: {}",
                o.status,
                stderr(&o)
            ));
            continue;
        }
        let ((ha, ra), (hb, rb)) = match (direct, read_csv(&b)) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) | (_, Err(e)) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let names_match = ha.len() == hb.len()
            && ha.first().map(String::as_str) == Some("T")
            && hb.first().map(String::as_str) == Some("t")
            && ha[1..] == hb[1..];
        if !names_match {
            failures.push(format!("{name}: deck columns {ha:?}, model columns {hb:?}"));
            continue;
        }
        if ra.len() != rb.len() {
            failures.push(format!(
                "{name}: {} rows from the deck, {} from the model",
                ra.len(),
                rb.len()
            ));
            continue;
        }
        let (d, i, j) = max_difference(&ra, &rb);
        if d > CONVERTED {
            failures.push(format!(
                "{name}: deck and converted model differ by {d:e} at t = {} in {}: {} vs {}",
                ra[i][0], ha[j], ra[i][j], rb[i][j]
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn thesis2_listing_has_the_title_the_print_list_and_e10_2_numbers() {
    let o = ergon(&["run", "tests/decks/thesis2.deck"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("PENDULUM WITH DAMPING AND A SPRING"));
    let header: Vec<&str> = lines.next().unwrap_or("").split_whitespace().collect();
    assert_eq!(header, ["T", "Q1", "DQ1DT"]);
    // E10.2 fields, one blank between them: q1(0) = 1.57 prints as 0.16E+01.
    assert_eq!(lines.next(), Some("  0.00E+00   0.16E+01  -0.10E-03"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 400, "{out}");
    assert!(rows.iter().all(|r| r.len() == 32), "{out}");
    // t = 0.5, the 51st print time: the reference has q1 = -1.1813, q1' = -4.7479.
    let half: Vec<&str> = rows[49].split_whitespace().collect();
    assert_eq!(half, ["0.50E+00", "-0.12E+01", "-0.47E+01"]);
}

/// Every bad deck (tests/decks/bad/*.deck), by name, sorted.
fn bad_decks() -> Vec<String> {
    decks_in("tests/decks/bad", 40)
}

/// The one "bad" deck whose only problem is a warning: the cards after EMAX are ignored.
const WARNING_ONLY: &str = "extra_cards";

#[test]
fn bad_decks_exit_1_and_write_no_csv() {
    let dir = scratch("bad");
    let mut failures = Vec::new();
    for name in bad_decks().into_iter().filter(|n| n != WARNING_ONLY) {
        let out = dir.join(format!("{name}.csv"));
        let o = run_to_csv(&format!("tests/decks/bad/{name}.deck"), &out, &[]);
        if o.status.code() != Some(1) {
            failures.push(format!(
                "{name}: exit {:?}, stderr:\n{}",
                o.status.code(),
                stderr(&o)
            ));
        } else if out.exists() {
            failures.push(format!("{name}: a CSV was written"));
        } else if !stderr(&o).contains("error") {
            failures.push(format!("{name}: no error on stderr:\n{}", stderr(&o)));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn bad_deck_messages_are_the_expected_files() {
    // One of each kind of mistake: structure, a number, an expression, a name, the encoding.
    let mut failures = Vec::new();
    for name in [
        "missing_end_forces",
        "bad_number",
        "unbalanced_open",
        "undefined_constant",
        "unknown_function",
        "wrong_arity",
        "algorithm_out_of_range",
        "not_utf8",
    ] {
        let expected =
            std::fs::read_to_string(root().join(format!("tests/decks/bad/{name}.stderr"))).unwrap();
        let o = ergon(&["run", &format!("tests/decks/bad/{name}.deck"), "-q"]);
        if stderr(&o) != expected {
            failures.push(format!(
                "{name}: stderr\n{}\nexpected\n{expected}",
                stderr(&o)
            ));
        }
    }
    for name in ["duplicate_constant", "caret_power", "missing_star"] {
        let expected =
            std::fs::read_to_string(root().join(format!("tests/decks/bad/{name}.stderr"))).unwrap();
        let o = ergon(&["run", &format!("tests/decks/bad/{name}.deck"), "-q"]);
        if !stderr(&o).contains(expected.trim_end()) {
            failures.push(format!(
                "{name}: stderr\n{}\ndoes not contain\n{expected}",
                stderr(&o)
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A deck that only draws a warning runs, says why on stderr, and ignores the extra card:
/// its rows are thesis1's.
#[test]
fn warning_only_deck_runs_like_thesis1() {
    let dir = scratch("warning");
    let out = dir.join("extra.csv");
    let o = run_to_csv(&format!("tests/decks/bad/{WARNING_ONLY}.deck"), &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let expected =
        std::fs::read_to_string(root().join(format!("tests/decks/bad/{WARNING_ONLY}.stderr")))
            .unwrap();
    assert!(stderr(&o).contains(expected.trim_end()), "{}", stderr(&o));
    let (h1, r1) = read_csv(&out).unwrap();
    let (h2, r2) = run_deck("thesis1", &[], &dir.join("thesis1.csv")).unwrap();
    assert_eq!(h1, h2);
    assert_eq!(r1, r2);
}
