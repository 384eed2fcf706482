//! Cards: the lines of a deck, their numbers and spans, and the END cards that close
//! the sections.

use ergon_syntax::{suggest, Span};

/// One card (one line of the deck text).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Card<'a> {
    /// The card number: the 1-based line number in the deck text.
    pub number: usize,
    /// The line, without its line ending.
    pub text: &'a str,
    /// Byte offset of the line in the deck text.
    pub start: usize,
}

impl Card<'_> {
    /// The span of the card's text without leading and trailing blanks.
    pub fn span(&self) -> Span {
        let lead = self.text.len() - self.text.trim_start().len();
        let body = self.text.trim();
        Span::new(self.start + lead, self.start + lead + body.len())
    }

    /// The text with blanks removed and letters in upper case: what a 1973 card reader
    /// made of the card, blanks being insignificant in Fortran.
    pub fn compact(&self) -> String {
        self.text
            .chars()
            .filter(|c| !c.is_whitespace())
            .map(|c| c.to_ascii_uppercase())
            .collect()
    }

    /// The card's text trimmed, for quoting in messages (long cards are shortened).
    pub fn quoted(&self) -> String {
        let t = self.text.trim();
        if t.chars().count() > 40 {
            let head: String = t.chars().take(37).collect();
            format!("{head}...")
        } else {
            t.to_string()
        }
    }

    /// True for a card with nothing but blanks.
    pub fn is_blank(&self) -> bool {
        self.text.trim().is_empty()
    }
}

/// Splits the deck into cards; blank cards are left out, but every card keeps its line
/// number, so "card 9" is line 9 of the file.
pub(crate) fn split_cards(text: &str) -> Vec<Card<'_>> {
    let mut cards = Vec::new();
    let mut start = 0;
    for (i, raw) in text.split('\n').enumerate() {
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let card = Card {
            number: i + 1,
            text: line,
            start,
        };
        start += raw.len() + 1;
        if !card.is_blank() {
            cards.push(card);
        }
    }
    cards
}

/// The END cards, as they must be written.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum EndCard {
    KineticEnergy,
    PotentialEnergy,
    DissipationFunction,
    Forces,
    Lagrangian,
    KineticPotential,
    Constants,
    InitialConditions,
    Print,
}

const ALL_ENDS: [EndCard; 9] = [
    EndCard::KineticEnergy,
    EndCard::PotentialEnergy,
    EndCard::DissipationFunction,
    EndCard::Forces,
    EndCard::Lagrangian,
    EndCard::KineticPotential,
    EndCard::Constants,
    EndCard::InitialConditions,
    EndCard::Print,
];

impl EndCard {
    /// The card as printed in the thesis.
    pub fn text(self) -> &'static str {
        match self {
            EndCard::KineticEnergy => "END OF KINETIC ENERGY",
            EndCard::PotentialEnergy => "END OF POTENTIAL ENERGY",
            EndCard::DissipationFunction => "END OF DISSIPATION FUNCTION",
            EndCard::Forces => "END OF FORCES",
            EndCard::Lagrangian => "END OF LAGRANGIAN",
            EndCard::KineticPotential => "END OF KINETIC POTENTIAL",
            EndCard::Constants => "END OF CONSTANTS",
            EndCard::InitialConditions => "END OF INITIAL CONDITIONS",
            EndCard::Print => "END OF PRINT",
        }
    }

    /// The card without blanks, as [`Card::compact`] gives it.
    fn compact(self) -> String {
        self.text().replace(' ', "")
    }

    /// The END card `compact` is exactly, if any.
    pub fn exact(compact: &str) -> Option<EndCard> {
        ALL_ENDS.into_iter().find(|e| e.compact() == compact)
    }

    /// For a card that is not an END card exactly: the END card it seems to be a
    /// misspelling of (it starts with `END`, or is a few letters away from one).
    pub fn misspelled(compact: &str) -> Option<Option<EndCard>> {
        let forms: Vec<String> = ALL_ENDS.iter().map(|e| e.compact()).collect();
        let close = suggest(compact, forms.iter().map(|s| s.as_str()))
            .and_then(|s| ALL_ENDS.into_iter().find(|e| e.compact() == s));
        if close.is_some() {
            return Some(close);
        }
        compact.starts_with("END").then_some(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cards_keep_line_numbers_and_skip_blanks() {
        let text = "A\r\n\n  B C \nD";
        let cards = split_cards(text);
        let nums: Vec<usize> = cards.iter().map(|c| c.number).collect();
        assert_eq!(nums, [1, 3, 4]);
        assert_eq!(cards[1].compact(), "BC");
        assert_eq!(&text[cards[1].span().range()], "B C");
        assert_eq!(cards[2].start, 11);
    }

    #[test]
    fn end_cards_exact_and_misspelled() {
        assert_eq!(EndCard::exact("ENDOFFORCES"), Some(EndCard::Forces));
        assert_eq!(EndCard::exact("ENDOFFORCE"), None);
        assert_eq!(
            EndCard::misspelled("ENDOFFORCE"),
            Some(Some(EndCard::Forces))
        );
        assert_eq!(
            EndCard::misspelled("EDNOFKINETICENERGY"),
            Some(Some(EndCard::KineticEnergy))
        );
        assert_eq!(EndCard::misspelled("ENDE"), Some(None));
        assert_eq!(EndCard::misspelled(".5*M1*DQ1DT**2"), None);
        assert_eq!(EndCard::misspelled("M1=1.0"), None);
    }
}
