//! File-based diagnostics tests: each `tests/diagnostics/model/NAME.erg` is checked through
//! the whole front end (parse, elaborate, derive, settings), and the rendered diagnostics must
//! equal `NAME.stderr` beside it; a file with the line `# diagnostics: run` is also run, and
//! its failure message is part of what is expected. `ERGON_BLESS=1` rewrites the expected
//! files.

mod common;

use ergon_engine::{Backend, RunOptions};

fn diagnose(source: &str, name: &str) -> String {
    let render = |d: &[ergon_syntax::Diagnostic]| ergon_syntax::render(d, source, name, false);
    let loaded = match ergon_engine::load(source) {
        Ok(l) => l,
        Err(d) => return render(&d),
    };
    let mut out = render(&loaded.warnings);
    let compiled = match ergon_engine::compile(loaded.model, Backend::Interpreter) {
        Ok(c) => c,
        Err(e) => {
            out += &match e.to_diagnostic() {
                Some(d) => render(&[d]),
                None => format!("error: {e}\n"),
            };
            return out;
        }
    };
    if let Err(e) = compiled.prepare(&RunOptions::default()) {
        out += &match e.to_diagnostic() {
            Some(d) => render(&[d]),
            None => format!("error: {e}\n"),
        };
    } else if source.contains("# diagnostics: run") {
        // A model that is valid but whose run fails (a singular configuration reached).
        match compiled.run(&RunOptions::default()) {
            Ok(run) => {
                if let Some(f) = run.failure {
                    // The state at the failure is left out: its last digits depend on the
                    // steps taken, which are not what this file checks.
                    let what = f.message.split(" at t = ").next().unwrap_or_default();
                    out += &format!("error: the simulation failed: {what} at t = {:.6}\n", f.t);
                }
            }
            Err(e) => out += &format!("error: {e}\n"),
        }
    }
    out
}

#[test]
fn model_diagnostics_match_expected_files() {
    let dir = common::root().join("tests/diagnostics/model");
    let bless = std::env::var_os("ERGON_BLESS").is_some();
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/diagnostics/model exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "erg"))
        .collect();
    entries.sort();
    assert!(entries.len() >= 10, "too few diagnostics cases");
    let mut failures = Vec::new();
    for path in entries {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(&path).unwrap();
        let got = diagnose(&source, &name);
        let expected_path = path.with_extension("stderr");
        if bless {
            std::fs::write(&expected_path, &got).unwrap();
            continue;
        }
        let want = std::fs::read_to_string(&expected_path).unwrap_or_default();
        if got.is_empty() {
            failures.push(format!("{name}: no diagnostic at all"));
        } else if got != want {
            failures.push(format!("{name}:\n--- expected\n{want}\n--- got\n{got}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
