//! Helpers shared by the CLI's end-to-end tests: run the `ergon` binary from the workspace
//! root, make scratch directories, read its output.

#![allow(dead_code)] // each test binary uses a different subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (the binary runs there, so paths like `models/...` resolve).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `ergon ARGS...` from the workspace root.
pub fn ergon(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ergon"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the ergon binary runs")
}

/// Runs `ergon run INPUT -q -o OUT EXTRA...`: a run that writes its CSV and prints no table.
pub fn run_to_csv(input: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", input, "-q", "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    ergon(&args)
}

/// The stems of the `*.deck` files in `dir` (relative to the workspace root), sorted; at
/// least `at_least` of them, so a moved folder fails loudly instead of testing nothing.
pub fn decks_in(dir: &str, at_least: usize) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "deck").then(|| p.file_stem()?.to_str().map(str::to_string))?
        })
        .collect();
    names.sort();
    assert!(names.len() >= at_least, "{dir} holds {names:?}");
    names
}

/// A fresh, empty scratch directory unique to this call: tests run in parallel threads of one
/// process and may pass the same `name`, so a counter keeps their directories apart.
pub fn scratch(name: &str) -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("ergon-cli-{}-{n}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The captured stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The captured stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
