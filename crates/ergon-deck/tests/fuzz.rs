//! The reader never panics: not on thesis decks with cards deleted, repeated, swapped or
//! typed over, not on soups of plausible cards, not on arbitrary bytes. And whenever a
//! deck is read, its converted model parses back to the same module.

mod common;

use common::{root, same_module};
use proptest::prelude::*;

fn thesis_cards() -> Vec<String> {
    let mut cards = Vec::new();
    for name in [
        "thesis1.deck",
        "thesis2.deck",
        "double_pendulum_conservative.deck",
    ] {
        let text = std::fs::read_to_string(root().join("tests/decks").join(name)).unwrap();
        cards.push(text.lines().map(str::to_string).collect::<Vec<_>>());
    }
    cards.concat()
}

/// Reads `text`; if a deck comes out, checks that its conversion parses back the same.
fn check(text: &str) -> Result<(), TestCaseError> {
    let r = ergon_deck::parse_deck(text);
    // Rendering must not panic either.
    let _ = ergon_syntax::render(&r.diagnostics, text, "fuzz.deck", false);
    if let Some(deck) = r.deck {
        prop_assert!(!r.diagnostics.iter().any(|d| d.is_error()));
        let erg = ergon_deck::to_erg(&deck, text);
        let (back, diags) = ergon_syntax::parse(&erg);
        prop_assert!(diags.is_empty(), "{erg}");
        if let Err(e) = same_module(&back, &deck.module) {
            return Err(TestCaseError::fail(format!("{e}\n{erg}")));
        }
    }
    Ok(())
}

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize),
    Duplicate(usize),
    Swap(usize, usize),
    Replace(usize, String),
    Insert(usize, usize),
    Type(usize, usize, char),
}

fn edit() -> impl Strategy<Value = Edit> {
    let any = 0usize..200;
    prop_oneof![
        any.clone().prop_map(Edit::Delete),
        any.clone().prop_map(Edit::Duplicate),
        (any.clone(), any.clone()).prop_map(|(a, b)| Edit::Swap(a, b)),
        (any.clone(), "[ -~]{0,12}").prop_map(|(a, s)| Edit::Replace(a, s)),
        (any.clone(), any.clone()).prop_map(|(a, b)| Edit::Insert(a, b)),
        (any.clone(), 0usize..80, prop::char::any()).prop_map(|(a, b, c)| Edit::Type(a, b, c)),
    ]
}

fn apply(base: &[String], donors: &[String], edits: &[Edit]) -> String {
    let mut cards = base.to_vec();
    for e in edits {
        if cards.is_empty() {
            break;
        }
        let n = cards.len();
        match e {
            Edit::Delete(i) => {
                cards.remove(i % n);
            }
            Edit::Duplicate(i) => {
                let c = cards[i % n].clone();
                cards.insert(i % n, c);
            }
            Edit::Swap(a, b) => cards.swap(a % n, b % n),
            Edit::Replace(i, s) => cards[i % n] = s.clone(),
            Edit::Insert(i, d) => cards.insert(i % n, donors[d % donors.len()].clone()),
            Edit::Type(i, at, c) => {
                let card = &mut cards[i % n];
                let mut chars: Vec<char> = card.chars().collect();
                let at = at % (chars.len() + 1);
                if at < chars.len() {
                    chars[at] = *c;
                } else {
                    chars.push(*c);
                }
                *card = chars.into_iter().collect();
            }
        }
    }
    cards.join("\n")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn mutated_thesis_decks_never_panic(which in 0usize..3, edits in prop::collection::vec(edit(), 1..6)) {
        let donors = thesis_cards();
        let name = ["thesis1.deck", "thesis2.deck", "double_pendulum_conservative.deck"][which];
        let text = std::fs::read_to_string(root().join("tests/decks").join(name)).unwrap();
        let base: Vec<String> = text.lines().map(str::to_string).collect();
        check(&apply(&base, &donors, &edits))?;
    }

    #[test]
    fn card_soups_never_panic(picks in prop::collection::vec(0usize..1000, 0..60), head in 0usize..3) {
        let donors = thesis_cards();
        let first = ["DISSIPATIVE SYSTEM", "CONSERVATIVE SYSTEM", ""][head];
        let mut cards = vec![first.to_string()];
        cards.extend(picks.iter().map(|&p| donors[p % donors.len()].clone()));
        check(&cards.join("\n"))?;
    }

    #[test]
    fn expression_cards_never_panic(body in "[A-Z0-9.+*/()=, DQT-]{0,60}") {
        let text = format!("CONSERVATIVE SYSTEM\n{body}\nEND OF LAGRANGIAN\nEND OF CONSTANTS\nEND OF INITIAL CONDITIONS\nEND OF PRINT\nX\n0\n1\n.1\n10\n1\n0\nREL\n.001\n");
        check(&text)?;
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let r = ergon_deck::parse_deck_bytes(&bytes);
        let _ = ergon_syntax::render(&r.diagnostics, &String::from_utf8_lossy(&bytes), "b", false);
    }
}
