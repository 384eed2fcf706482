//! Helpers shared by the integration tests.

use std::path::PathBuf;

/// The workspace root (the decks live in `tests/decks/` there).
#[allow(dead_code)]
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The `.deck` files directly in `dir`, sorted.
#[allow(dead_code)]
pub fn decks_in(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .expect("deck directory exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "deck"))
        .collect();
    v.sort();
    v
}

/// The `Debug` form of a value with every `Span { start: .., end: .. }` removed, so
/// that two syntax trees compare equal when they differ only in where they were read.
#[allow(dead_code)]
pub fn without_spans(debug: &str) -> String {
    let mut out = String::with_capacity(debug.len());
    let mut rest = debug;
    while let Some(i) = rest.find("Span { start: ") {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let close = after.find('}').map_or(after.len(), |j| j + 1);
        out.push_str("Span");
        rest = &after[close..];
    }
    out.push_str(rest);
    out
}

/// Compares two modules statement by statement, spans aside; the error names the first
/// statement that differs.
#[allow(dead_code)]
pub fn same_module(got: &ergon_syntax::Module, want: &ergon_syntax::Module) -> Result<(), String> {
    if got.stmts.len() != want.stmts.len() {
        return Err(format!(
            "{} statements, expected {}",
            got.stmts.len(),
            want.stmts.len()
        ));
    }
    for (i, (a, b)) in got.stmts.iter().zip(&want.stmts).enumerate() {
        let (a, b) = (
            without_spans(&format!("{a:?}")),
            without_spans(&format!("{b:?}")),
        );
        if a != b {
            return Err(format!("statement {}:\n  got  {a}\n  want {b}", i + 1));
        }
    }
    Ok(())
}
