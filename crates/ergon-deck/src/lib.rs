//! The 1973 LEANS III card decks: this crate reads a deck (system card, energies, forces,
//! constants, initial conditions, print list, title, simulation data) into the same
//! `ergon_syntax::Module` the `.erg` parser produces, with every span a byte offset into
//! the deck text so that later diagnostics point at the card, and prints a deck as an
//! equivalent `.erg` model. It owns the card-deck format and nothing else, and depends
//! only on `ergon-syntax` (elaboration, mechanics and running are the other crates' work
//! on the module it returns). It is hand-written because no crate reads LEANS decks, and
//! the format needs Fortran's rules — blanks insignificant everywhere, a statement run
//! over several cards, END cards as section markers — with messages that name the card.
//!
//! ```
//! let deck = "CONSERVATIVE SYSTEM\n.5*M*DQDT**2-.5*K*Q**2\nEND OF LAGRANGIAN\n\
//!             M=1.0\nK=4.0\nEND OF CONSTANTS\nQ=1.0\nDQDT=0.0\nEND OF INITIAL CONDITIONS\n\
//!             T\nQ\nEND OF PRINT\nOSCILLATOR\n0.0\n1.0\n.1\n100\n3\n0\nREL\n1.0E-06\n";
//! assert!(ergon_deck::looks_like_deck(deck));
//! let result = ergon_deck::parse_deck(deck);
//! assert!(result.diagnostics.is_empty());
//! let deck_read = result.deck.unwrap();
//! let erg = ergon_deck::to_erg(&deck_read, deck);
//! assert!(erg.contains("L = .5*M*Q'^2 - .5*K*Q^2"));
//! assert!(erg.contains("method = leans3, error = rel, rtol = 1.0E-06, nmax = 100"));
//! ```

mod build;
mod cards;
mod data;
mod deck;
mod erg;
mod expr;
mod items;
mod lex;
mod names;
mod reader;

pub use deck::{Deck, DeckKind, DeckNorm, DeckResult, PrintItem, PrintWhat};
pub use erg::to_erg;

use ergon_syntax::{suggest, Diagnostic, Span};

/// The card number (line number) at which `span` starts.
pub(crate) fn card_of(deck: &str, span: Span) -> usize {
    ergon_syntax::line_col(deck, span.start).0
}

/// True when the first non-blank card says `DISSIPATIVE SYSTEM` or `CONSERVATIVE
/// SYSTEM`, blanks and case aside, or is a near miss of one (so that a misspelled
/// system card is still read as a deck and reported as such).
pub fn looks_like_deck(text: &str) -> bool {
    let Some(first) = text.lines().find(|l| !l.trim().is_empty()) else {
        return false;
    };
    let compact: String = first
        .chars()
        .filter(|c| !c.is_whitespace())
        .map(|c| c.to_ascii_uppercase())
        .collect();
    let forms = ["DISSIPATIVESYSTEM", "CONSERVATIVESYSTEM"];
    forms.contains(&compact.as_str()) || suggest(&compact, forms).is_some()
}

/// Reads a deck. Never panics; every problem is a diagnostic pointing at its card.
pub fn parse_deck(text: &str) -> DeckResult {
    if let Some(d) = refuse(text) {
        return DeckResult {
            deck: None,
            diagnostics: vec![d],
        };
    }
    let mut reader = reader::Reader::new(text, cards::split_cards(text));
    let raw = reader.read();
    let mut diagnostics = std::mem::take(&mut reader.diags);
    let deck = match raw {
        Ok(raw) => build::build(text, raw, &mut diagnostics),
        Err(reader::Fatal) => None,
    };
    DeckResult { deck, diagnostics }
}

/// Reads a deck given as bytes: invalid UTF-8 is one error (its span is valid in
/// `String::from_utf8_lossy(bytes)`, which is the text to render it against).
pub fn parse_deck_bytes(bytes: &[u8]) -> DeckResult {
    // A NUL says "binary" more plainly than the first invalid UTF-8 sequence does.
    if let Some(at) = bytes.iter().position(|&b| b == 0) {
        return DeckResult {
            deck: None,
            diagnostics: vec![nul_error(at)],
        };
    }
    match std::str::from_utf8(bytes) {
        Ok(text) => parse_deck(text),
        Err(e) => {
            let at = e.valid_up_to();
            DeckResult {
                deck: None,
                diagnostics: vec![Diagnostic::error(
                    "the deck is not text: it contains bytes that are not UTF-8",
                    Span::new(at, at + 1),
                    "not text",
                )
                .with_help(
                    "a card deck is a plain text file, one card per line; is this a binary file?",
                )],
            }
        }
    }
}

fn nul_error(at: usize) -> Diagnostic {
    Diagnostic::error(
        "the deck contains a NUL byte",
        Span::new(at, at + 1),
        "NUL byte",
    )
    .with_help("a card deck is a plain text file, one card per line; is this a binary file?")
}

/// Input that is not a deck at all: empty, too large, or binary.
fn refuse(text: &str) -> Option<Diagnostic> {
    if u32::try_from(text.len()).is_err() {
        return Some(Diagnostic::error(
            "the deck is too large (4 GiB or more)",
            Span::point(0),
            "",
        ));
    }
    if let Some(at) = text.find('\0') {
        return Some(nul_error(at));
    }
    if let Some((at, c)) = text
        .char_indices()
        .find(|&(_, c)| c.is_control() && !matches!(c, '\n' | '\r' | '\t'))
    {
        let n = card_of(text, Span::point(at));
        return Some(
            Diagnostic::error(
                format!("card {n}: unexpected control character U+{:04X}", c as u32),
                Span::new(at, at + c.len_utf8()),
                "invisible character",
            )
            .with_help(
                "a card deck is a plain text file, one card per line; is this the right file?",
            ),
        );
    }
    if text.trim().is_empty() {
        return Some(
            Diagnostic::error("the deck is empty", Span::point(0), "no cards").with_help(
                "a deck starts with a `DISSIPATIVE SYSTEM` or `CONSERVATIVE SYSTEM` card",
            ),
        );
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deck_detection() {
        assert!(looks_like_deck("\n  dissipative   system\nX"));
        assert!(looks_like_deck("CONSERVATIVE SYSTEM"));
        assert!(looks_like_deck("DISIPATIVE SYSTEM"));
        assert!(!looks_like_deck("title \"x\"\nparam m = 1"));
        assert!(!looks_like_deck(""));
    }

    #[test]
    fn refused_inputs_give_one_error() {
        for text in ["", "  \n\n", "DISSIPATIVE\0SYSTEM", "A\u{1}B"] {
            let r = parse_deck(text);
            assert!(r.deck.is_none());
            assert_eq!(r.diagnostics.len(), 1, "{text:?}: {:?}", r.diagnostics);
        }
        let r = parse_deck_bytes(b"DISSIPATIVE SYSTEM\n\xff\xfe");
        assert_eq!(r.diagnostics.len(), 1);
        assert_eq!(r.diagnostics[0].primary.span, Span::new(19, 20));
    }
}
