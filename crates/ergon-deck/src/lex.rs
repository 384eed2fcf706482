//! Fortran-style tokens: blanks are insignificant, so a card is first reduced to its
//! non-blank characters (each remembering its byte offset in the deck), then split
//! into names, numbers and operators. A statement spread over several cards is lexed
//! as one stream, so even a name broken across two cards is read as one name.

use ergon_syntax::{Diagnostic, Span};

use crate::card_of;
use crate::cards::Card;

/// A token kind; names are in upper case.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    Ident(String),
    /// A number: `text` is the literal with blanks removed and a Fortran `D` exponent
    /// written as `E`, so that it reads the same in a `.erg` file.
    Number {
        text: String,
        value: f64,
    },
    Plus,
    Minus,
    Star,
    Slash,
    /// `**`
    Power,
    LParen,
    RParen,
    Comma,
    Assign,
}

impl Tok {
    /// The token as it would be written, for messages.
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(n) => format!("`{n}`"),
            Tok::Number { text, .. } => format!("`{text}`"),
            Tok::Plus => "`+`".into(),
            Tok::Minus => "`-`".into(),
            Tok::Star => "`*`".into(),
            Tok::Slash => "`/`".into(),
            Tok::Power => "`**`".into(),
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::Comma => "`,`".into(),
            Tok::Assign => "`=`".into(),
        }
    }
}

/// A token and the deck text it was read from (blanks inside included).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    pub tok: Tok,
    pub span: Span,
}

/// Lexes the cards as one statement.
pub(crate) fn lex(deck: &str, cards: &[Card<'_>]) -> Result<Vec<Token>, Diagnostic> {
    let chars: Vec<(char, usize)> = cards
        .iter()
        .flat_map(|c| {
            c.text
                .char_indices()
                .filter(|(_, ch)| !ch.is_whitespace())
                .map(move |(i, ch)| (ch.to_ascii_uppercase(), c.start + i))
        })
        .collect();
    Lexer {
        deck,
        chars,
        pos: 0,
    }
    .run()
}

struct Lexer<'a> {
    deck: &'a str,
    chars: Vec<(char, usize)>,
    pos: usize,
}

impl Lexer<'_> {
    fn peek(&self, n: usize) -> Option<char> {
        self.chars.get(self.pos + n).map(|&(c, _)| c)
    }

    /// The deck span of the characters `from..to` of the stream.
    fn span(&self, from: usize, to: usize) -> Span {
        let start = self.chars[from].1;
        let (c, last) = self.chars[to - 1];
        Span::new(start, last + c.len_utf8())
    }

    fn text(&self, from: usize, to: usize) -> String {
        self.chars[from..to].iter().map(|&(c, _)| c).collect()
    }

    fn run(mut self) -> Result<Vec<Token>, Diagnostic> {
        let mut out = Vec::new();
        while let Some(c) = self.peek(0) {
            let from = self.pos;
            let tok = match c {
                'A'..='Z' => {
                    while self.peek(0).is_some_and(|c| c.is_ascii_alphanumeric()) {
                        self.pos += 1;
                    }
                    Tok::Ident(self.text(from, self.pos))
                }
                '0'..='9' => self.number()?,
                '.' if self.peek(1).is_some_and(|c| c.is_ascii_digit()) => self.number()?,
                _ => {
                    self.pos += 1;
                    match c {
                        '+' => Tok::Plus,
                        '-' => Tok::Minus,
                        '/' => Tok::Slash,
                        '(' => Tok::LParen,
                        ')' => Tok::RParen,
                        ',' => Tok::Comma,
                        '=' => Tok::Assign,
                        '*' if self.peek(0) == Some('*') => {
                            self.pos += 1;
                            Tok::Power
                        }
                        '*' => Tok::Star,
                        _ => return Err(self.unexpected(from, c)),
                    }
                }
            };
            out.push(Token {
                tok,
                span: self.span(from, self.pos),
            });
        }
        Ok(out)
    }

    fn digits(&mut self) -> usize {
        let from = self.pos;
        while self.peek(0).is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        self.pos - from
    }

    /// `digits [. digits] [E|D [+-] digits]` or `. digits ...`. Letters, digits or dots
    /// glued on make the whole run one bad number, as written.
    fn number(&mut self) -> Result<Tok, Diagnostic> {
        let from = self.pos;
        self.digits();
        if self.peek(0) == Some('.') {
            self.pos += 1;
            self.digits();
        }
        if matches!(self.peek(0), Some('E' | 'D')) {
            let signed = matches!(self.peek(1), Some('+' | '-'));
            let at = if signed { 2 } else { 1 };
            if self.peek(at).is_some_and(|c| c.is_ascii_digit()) {
                self.pos += at;
                self.digits();
            }
        }
        let glued = self.pos;
        while self
            .peek(0)
            .is_some_and(|c| c.is_ascii_alphanumeric() || c == '.')
        {
            self.pos += 1;
        }
        let written = self.text(from, self.pos);
        let span = self.span(from, self.pos);
        let n = card_of(self.deck, span);
        if self.pos > glued {
            let rest = self.text(glued, self.pos);
            let help = if rest.contains('.') {
                "a number has at most one decimal point"
            } else if rest.starts_with(['E', 'D']) {
                "an exponent needs digits: `1.0E-05`, `1.E3`"
            } else {
                "to multiply a number by a name, write `*` between them"
            };
            return Err(Diagnostic::error(
                format!("card {n}: bad number `{written}`"),
                span,
                "not a valid number",
            )
            .with_help(help));
        }
        let text = written.replace('D', "E");
        match text.parse::<f64>() {
            Ok(value) if value.is_finite() => Ok(Tok::Number { text, value }),
            _ => Err(Diagnostic::error(
                format!("card {n}: number `{written}` is too large"),
                span,
                "larger than the largest floating-point number (about 1.8E+308)",
            )),
        }
    }

    fn unexpected(&self, at: usize, c: char) -> Diagnostic {
        let span = self.span(at, at + 1);
        let n = card_of(self.deck, span);
        let help = match c {
            '.' => "a number needs a digit next to its decimal point: `0.5` or `.5`",
            '^' => "write `**` for a power",
            _ => "a statement holds names, numbers, `+ - * / **`, parentheses, commas and `=`",
        };
        Diagnostic::error(
            format!("card {n}: unexpected character `{c}`"),
            span,
            "not part of a Fortran expression",
        )
        .with_help(help)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cards::split_cards;

    fn toks(text: &str) -> Result<Vec<Tok>, Diagnostic> {
        let cards = split_cards(text);
        lex(text, &cards).map(|v| v.into_iter().map(|t| t.tok).collect())
    }

    fn num(text: &str, value: f64) -> Tok {
        Tok::Number {
            text: text.into(),
            value,
        }
    }

    #[test]
    fn blanks_are_insignificant_and_case_folds() {
        let got = toks(".5 * m 1*DQ1 DT* *2").unwrap();
        assert_eq!(
            got,
            [
                num(".5", 0.5),
                Tok::Star,
                Tok::Ident("M1".into()),
                Tok::Star,
                Tok::Ident("DQ1DT".into()),
                Tok::Power,
                num("2", 2.0),
            ]
        );
    }

    #[test]
    fn fortran_numbers() {
        assert_eq!(toks("1.0E-05").unwrap(), [num("1.0E-05", 1e-5)]);
        assert_eq!(toks("1.E3").unwrap(), [num("1.E3", 1e3)]);
        assert_eq!(toks(". 5").unwrap(), [num(".5", 0.5)]);
        assert_eq!(toks("2.5D+2").unwrap(), [num("2.5E+2", 250.0)]);
        assert_eq!(toks("+1.0").unwrap(), [Tok::Plus, num("1.0", 1.0)]);
    }

    #[test]
    fn a_name_split_over_two_cards_is_one_name() {
        assert_eq!(
            toks("A*DQ1\nDT").unwrap(),
            [
                Tok::Ident("A".into()),
                Tok::Star,
                Tok::Ident("DQ1DT".into())
            ]
        );
    }

    #[test]
    fn spans_cover_the_written_text() {
        let text = "X = DQ1 DT";
        let cards = split_cards(text);
        let t = lex(text, &cards).unwrap();
        assert_eq!(&text[t[2].span.range()], "DQ1 DT");
    }

    #[test]
    fn bad_numbers_and_characters() {
        let e = toks("1.2.3").unwrap_err();
        assert_eq!(e.message, "card 1: bad number `1.2.3`");
        let e = toks("\nA+2X").unwrap_err();
        assert_eq!(e.message, "card 2: bad number `2X`");
        let e = toks("1.5E").unwrap_err();
        assert_eq!(
            e.help.as_deref(),
            Some("an exponent needs digits: `1.0E-05`, `1.E3`")
        );
        let e = toks("A;B").unwrap_err();
        assert_eq!(e.message, "card 1: unexpected character `;`");
        assert!(toks("1E999").unwrap_err().message.contains("too large"));
    }
}
