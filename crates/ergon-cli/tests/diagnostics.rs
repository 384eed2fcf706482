//! File-based tests of the command line's own messages: each `tests/diagnostics/cli/NAME.args`
//! is a command line (one argument per line) run in that folder, and `NAME.stderr` beside it
//! holds `exit status N` and then the expected stderr exactly. `ERGON_BLESS=1` rewrites the
//! expected files. The inputs are in the same folder; no case may write a file there (every
//! case is refused before anything is written, and the test checks the folder is unchanged).

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// Name and size (or link target) of every entry of `dir`, to see that nothing was written.
fn listing(dir: &Path) -> BTreeMap<String, String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let meta = std::fs::symlink_metadata(e.path()).unwrap();
            let what = if meta.file_type().is_symlink() {
                format!("-> {}", std::fs::read_link(e.path()).unwrap().display())
            } else {
                format!("{} bytes", meta.len())
            };
            (e.file_name().to_string_lossy().into_owned(), what)
        })
        .collect()
}

#[test]
fn cli_diagnostics_match_expected_files() {
    let dir = common::root().join("tests/diagnostics/cli");
    let bless = std::env::var_os("ERGON_BLESS").is_some();
    let mut cases: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/diagnostics/cli exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "args"))
        .collect();
    cases.sort();
    assert!(
        cases.len() >= 20,
        "too few command-line cases: {}",
        cases.len()
    );
    let before = listing(&dir);
    let mut failures = Vec::new();
    for case in cases {
        let name = case.file_stem().unwrap().to_string_lossy().into_owned();
        let args: Vec<String> = std::fs::read_to_string(&case)
            .unwrap()
            .lines()
            .map(str::to_string)
            .collect();
        let out = Command::new(env!("CARGO_BIN_EXE_ergon"))
            .args(&args)
            .current_dir(&dir)
            .env_remove("RUST_BACKTRACE")
            .output()
            .expect("the ergon binary runs");
        let got = format!(
            "exit status {}\n{}",
            out.status
                .code()
                .map_or("none (a signal)".to_string(), |c| c.to_string()),
            String::from_utf8_lossy(&out.stderr)
        );
        let expected_path = case.with_extension("stderr");
        if bless {
            std::fs::write(&expected_path, &got).unwrap();
            continue;
        }
        let want = std::fs::read_to_string(&expected_path).unwrap_or_default();
        if got != want {
            failures.push(format!("{name}:\n--- expected\n{want}\n--- got\n{got}"));
        }
    }
    if !bless {
        assert_eq!(
            listing(&dir),
            before,
            "a refused command wrote into the folder"
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
