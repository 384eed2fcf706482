//! File-based diagnostics tests: every `tests/diagnostics/syntax/NAME.erg` at the workspace
//! root is parsed, its diagnostics rendered without color (path shown as `NAME.erg`) and
//! compared with `NAME.stderr` beside it. Run with `ERGON_BLESS=1` to rewrite the
//! expected files, then read every changed one.

use std::fs;
use std::path::{Path, PathBuf};

fn cases_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/diagnostics/syntax")
}

#[test]
fn syntax_diagnostics_match_expected_files() {
    let bless = std::env::var("ERGON_BLESS").is_ok_and(|v| v == "1");
    let mut cases: Vec<PathBuf> = fs::read_dir(cases_dir())
        .expect("tests/diagnostics/syntax exists")
        .map(|e| e.expect("readable directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "erg"))
        .collect();
    cases.sort();
    assert!(
        cases.len() >= 12,
        "expected at least 12 cases, found {}",
        cases.len()
    );

    let mut failures = Vec::new();
    for case in &cases {
        let source = fs::read_to_string(case).expect("case is UTF-8 text");
        let name = case
            .file_name()
            .and_then(|n| n.to_str())
            .expect("file name");
        let (_, diags) = ergon_syntax::parse(&source);
        let actual = ergon_syntax::render(&diags, &source, name, false);
        // The renderer's `--> path:line:col` must agree with `line_col`.
        for d in &diags {
            let (line, col) = ergon_syntax::line_col(&source, d.primary.span.start);
            let header = format!("--> {name}:{line}:{col}\n");
            assert!(
                actual.contains(&header),
                "{name}: no `{header}` in\n{actual}"
            );
        }
        let expected_path = case.with_extension("stderr");
        if bless {
            fs::write(&expected_path, &actual).expect("write .stderr");
            continue;
        }
        let expected = fs::read_to_string(&expected_path).unwrap_or_default();
        if actual != expected {
            failures.push(format!(
                "--- {name}: expected ---\n{expected}\n--- {name}: actual ---\n{actual}"
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} case(s) differ (ERGON_BLESS=1 rewrites them):\n{}",
        failures.len(),
        failures.join("\n")
    );
}
