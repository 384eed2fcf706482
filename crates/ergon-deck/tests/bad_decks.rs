//! File-based diagnostics tests: each `tests/decks/bad/NAME.deck` is read, and its
//! rendered diagnostics must equal `NAME.stderr` beside it. `ERGON_BLESS=1` rewrites
//! the expected files instead.

mod common;

use common::decks_in;

/// What `ergon run` would print for the deck (without colour).
fn diagnose(bytes: &[u8], path: &str) -> String {
    let result = ergon_deck::parse_deck_bytes(bytes);
    let text = String::from_utf8_lossy(bytes);
    ergon_syntax::render(&result.diagnostics, &text, path, false)
}

#[test]
fn bad_deck_diagnostics_match_expected_files() {
    let bless = std::env::var_os("ERGON_BLESS").is_some();
    let decks = decks_in("tests/decks/bad");
    assert!(decks.len() >= 15, "too few bad decks");
    let mut failures = Vec::new();
    for path in decks {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let shown = format!("tests/decks/bad/{name}");
        let bytes = std::fs::read(&path).unwrap();
        let got = diagnose(&bytes, &shown);
        let expected_path = path.with_extension("stderr");
        if bless {
            std::fs::write(&expected_path, &got).unwrap();
            continue;
        }
        let want = std::fs::read_to_string(&expected_path).unwrap_or_default();
        if got.is_empty() {
            failures.push(format!("{name}: no diagnostic at all"));
        } else if got != want {
            failures.push(format!("{name}:\n{}", diff(&want, &got)));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every bad deck but the one whose only problem is a warning yields no deck.
#[test]
fn bad_decks_yield_no_deck() {
    for path in decks_in("tests/decks/bad") {
        let bytes = std::fs::read(&path).unwrap();
        let r = ergon_deck::parse_deck_bytes(&bytes);
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name == "extra_cards.deck" {
            assert!(r.deck.is_some() && !r.diagnostics.iter().any(|d| d.is_error()));
            continue;
        }
        assert!(r.deck.is_none(), "{name} was read as a deck");
        assert!(
            r.diagnostics.iter().any(|d| d.is_error()),
            "{name}: no error"
        );
    }
}

/// A line diff good enough to see what changed in a few dozen lines.
fn diff(want: &str, got: &str) -> String {
    let w: Vec<&str> = want.lines().collect();
    let g: Vec<&str> = got.lines().collect();
    let mut out = String::new();
    for i in 0..w.len().max(g.len()) {
        match (w.get(i), g.get(i)) {
            (Some(a), Some(b)) if a == b => out.push_str(&format!("  {a}\n")),
            (a, b) => {
                if let Some(a) = a {
                    out.push_str(&format!("- {a}\n"));
                }
                if let Some(b) = b {
                    out.push_str(&format!("+ {b}\n"));
                }
            }
        }
    }
    out
}
