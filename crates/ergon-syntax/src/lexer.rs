//! The lexer: source text to tokens, on demand.
//!
//! It is a cursor the parser pulls tokens from, rather than a pass producing a token
//! vector, because the unit text of `param m = 1 [lbf s/ft]` is free text that is not
//! tokenized, and only the parser knows when a `[` opens a unit. Cloning the lexer gives
//! cheap lookahead. Lexical errors are returned as [`Tok::Error`] tokens carrying their
//! diagnostic, so that lookahead never reports anything twice and text skipped as a unit
//! never reports anything at all.

use crate::diagnostic::Diagnostic;
use crate::span::Span;

/// Token kinds. Names and numbers are read back from the source through the span.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    Ident,
    Number,
    /// A string literal, escapes resolved.
    Str(String),
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Colon,
    Assign,
    EqEq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Plus,
    Minus,
    Star,
    Slash,
    /// `^` or `**`.
    Caret,
    Prime,
    DotDot,
    Newline,
    Eof,
    Error(Box<Diagnostic>),
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    pub kind: Tok,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub(crate) struct Lexer<'s> {
    src: &'s str,
    pos: usize,
}

const NUMBER_HELP: &str = "numbers look like `2`, `0.5`, `.5`, `5.`, `1e-5` or `1.0E-05`";

impl<'s> Lexer<'s> {
    pub fn new(src: &'s str) -> Self {
        // A byte-order mark is an editor artefact, not content.
        let pos = if src.starts_with('\u{feff}') { 3 } else { 0 };
        Lexer { src, pos }
    }

    fn peek_char(&self) -> Option<char> {
        self.src[self.pos..].chars().next()
    }

    fn peek_char_at(&self, n: usize) -> Option<char> {
        self.src[self.pos..].chars().nth(n)
    }

    fn bump_char(&mut self) -> Option<char> {
        let c = self.peek_char()?;
        self.pos += c.len_utf8();
        Some(c)
    }

    fn token(&self, kind: Tok, start: usize) -> Token {
        Token {
            kind,
            span: Span::new(start, self.pos),
        }
    }

    fn error(&self, start: usize, diag: Diagnostic) -> Token {
        self.token(Tok::Error(Box::new(diag)), start)
    }

    /// Skips blanks and a comment; stops at a newline.
    fn skip_trivia(&mut self) {
        while let Some(c) = self.peek_char() {
            if c == '#' {
                let rest = &self.src[self.pos..];
                self.pos += rest.find('\n').unwrap_or(rest.len());
            } else if c != '\n' && c.is_whitespace() {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
    }

    pub fn next_token(&mut self) -> Token {
        self.skip_trivia();
        let start = self.pos;
        let Some(c) = self.bump_char() else {
            return self.token(Tok::Eof, start);
        };
        let two = |lx: &mut Self, next: char, yes: Tok, no: Tok| {
            if lx.peek_char() == Some(next) {
                lx.pos += next.len_utf8();
                yes
            } else {
                no
            }
        };
        let kind = match c {
            '\n' => Tok::Newline,
            '(' => Tok::LParen,
            ')' => Tok::RParen,
            '[' => Tok::LBracket,
            ']' => Tok::RBracket,
            ',' => Tok::Comma,
            ':' => Tok::Colon,
            '+' => Tok::Plus,
            '-' => Tok::Minus,
            '/' => Tok::Slash,
            '^' => Tok::Caret,
            '\'' => Tok::Prime,
            '*' => two(self, '*', Tok::Caret, Tok::Star),
            '=' => two(self, '=', Tok::EqEq, Tok::Assign),
            '<' => two(self, '=', Tok::Le, Tok::Lt),
            '>' => two(self, '=', Tok::Ge, Tok::Gt),
            '!' if self.peek_char() == Some('=') => {
                self.pos += 1;
                Tok::Ne
            }
            '.' if self.peek_char() == Some('.') => {
                self.pos += 1;
                Tok::DotDot
            }
            '.' if self.peek_char().is_some_and(|c| c.is_ascii_digit()) => {
                return self.number(start);
            }
            '0'..='9' => return self.number(start),
            '"' => return self.string(start),
            c if c.is_alphabetic() || c == '_' => {
                while self
                    .peek_char()
                    .is_some_and(|c| c.is_alphanumeric() || c == '_')
                {
                    self.bump_char();
                }
                Tok::Ident
            }
            c => return self.unexpected(start, c),
        };
        self.token(kind, start)
    }

    fn eat_digits(&mut self) -> usize {
        let from = self.pos;
        while self.peek_char().is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        self.pos - from
    }

    /// `digits [. digits] [e [+-] digits]`, or `. digits ...`; the first character is
    /// already consumed. Letters, digits or single dots glued to a number make the whole
    /// run one bad number, so `1.2.3` and `2x` are reported as written.
    fn number(&mut self, start: usize) -> Token {
        self.pos = start;
        self.eat_digits();
        if self.peek_char() == Some('.') && self.peek_char_at(1) != Some('.') {
            self.pos += 1;
            self.eat_digits();
        }
        let mut problem = None;
        if matches!(self.peek_char(), Some('e' | 'E')) {
            let sign = matches!(self.peek_char_at(1), Some('+' | '-'));
            let digit_at = if sign { 2 } else { 1 };
            if self
                .peek_char_at(digit_at)
                .is_some_and(|c| c.is_ascii_digit())
            {
                self.pos += digit_at;
                self.eat_digits();
            } else if sign || !self.peek_char_at(1).is_some_and(is_word) {
                self.pos += digit_at;
                problem = Some("an exponent needs digits after the `e`, as in `1e5` or `1e-5`");
            }
        }
        let glued_from = self.pos;
        loop {
            match self.peek_char() {
                Some('.') if self.peek_char_at(1) == Some('.') => break,
                Some(c) if c == '.' || is_word(c) => self.pos += c.len_utf8(),
                _ => break,
            }
        }
        let text = &self.src[start..self.pos];
        if self.pos > glued_from && problem.is_none() {
            let glued = &self.src[glued_from..self.pos];
            problem = Some(if glued.contains('.') {
                "a number has at most one decimal point"
            } else if glued.starts_with(|c: char| c.is_alphabetic() || c == '_') {
                "a name cannot start with a digit; to multiply, write `*` between a number and a name"
            } else {
                NUMBER_HELP
            });
        }
        if let Some(help) = problem {
            let diag = Diagnostic::error(
                format!("bad number `{text}`"),
                Span::new(start, self.pos),
                "not a valid number",
            )
            .with_help(help);
            return self.error(start, diag);
        }
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => self.token(Tok::Number, start),
            Ok(_) => {
                let diag = Diagnostic::error(
                    format!("number `{text}` is too large"),
                    Span::new(start, self.pos),
                    "larger than the largest floating-point number (about 1.8e308)",
                );
                self.error(start, diag)
            }
            Err(_) => {
                let diag = Diagnostic::error(
                    format!("bad number `{text}`"),
                    Span::new(start, self.pos),
                    "not a valid number",
                )
                .with_help(NUMBER_HELP);
                self.error(start, diag)
            }
        }
    }

    /// A `"..."` string on one line; `\"` and `\\` are the only escapes.
    fn string(&mut self, start: usize) -> Token {
        let mut value = String::new();
        loop {
            match self.peek_char() {
                None | Some('\n') => {
                    let end = self.src[start..self.pos].trim_end_matches('\r').len() + start;
                    let diag = Diagnostic::error(
                        "unterminated string",
                        Span::new(start, end),
                        "this string has no closing `\"`",
                    )
                    .with_help("a string ends with `\"` on the line where it starts");
                    return self.error(start, diag);
                }
                Some('"') => {
                    self.pos += 1;
                    return self.token(Tok::Str(value), start);
                }
                Some('\\') if matches!(self.peek_char_at(1), Some('"' | '\\')) => {
                    self.pos += 1;
                    value.extend(self.bump_char());
                }
                Some(c) => {
                    self.pos += c.len_utf8();
                    value.push(c);
                }
            }
        }
    }

    fn unexpected(&mut self, start: usize, c: char) -> Token {
        if c.is_control() || is_invisible(c) {
            // A run of control characters is one problem (likely a binary file), not many.
            let mut count = 1;
            while self
                .peek_char()
                .is_some_and(|c| (c.is_control() && c != '\n') || is_invisible(c))
            {
                self.bump_char();
                count += 1;
            }
            let (message, label) = if count == 1 {
                (
                    format!("unexpected control character U+{:04X}", c as u32),
                    "invisible character".to_string(),
                )
            } else {
                (
                    "unexpected control characters".to_string(),
                    format!(
                        "{count} invisible characters, starting with U+{:04X}",
                        c as u32
                    ),
                )
            };
            let diag = Diagnostic::error(message, Span::new(start, self.pos), label)
                .with_help("a model file is plain text; is this the right file?");
            return self.error(start, diag);
        }
        if (c == '&' || c == '|') && self.peek_char() == Some(c) {
            self.pos += 1;
        }
        let text = &self.src[start..self.pos];
        let help = match c {
            '!' => "write `not x` for logical negation and `!=` for \"not equal\"",
            '&' => "write `and` to combine conditions",
            '|' => "write `or` to combine conditions",
            ';' => "write each statement on its own line",
            '{' | '}' => "group with `(` and `)`",
            '%' => "there is no remainder operator",
            '.' => "a number needs a digit next to its decimal point: `0.5` or `.5`",
            '\u{2212}' => "this is a Unicode minus sign; type `-` instead",
            '\u{00D7}' | '\u{22C5}' | '\u{00B7}' => "type `*` to multiply",
            '\u{2018}' | '\u{2019}' | '\u{2032}' => "type `'` for a time derivative",
            '\u{201C}' | '\u{201D}' => "type `\"` to quote a string",
            _ => "names are letters, digits and `_`; operators are `+ - * / ^ ** < <= > >= == !=`",
        };
        let diag = Diagnostic::error(
            format!("unexpected character `{text}`"),
            Span::new(start, self.pos),
            "not part of the model language",
        )
        .with_help(help);
        self.error(start, diag)
    }

    /// Reads the free unit text after the `[` just lexed at `open`, up to the matching
    /// `]` on the same line. Returns the trimmed text and the span of the whole `[...]`.
    pub fn unit(&mut self, open: Span) -> Result<(String, Span), Diagnostic> {
        let body_start = self.pos;
        let mut depth = 0usize;
        while let Some(c) = self.peek_char() {
            match c {
                '\n' => break,
                '[' => depth += 1,
                ']' if depth == 0 => {
                    let text = self.src[body_start..self.pos].trim().to_string();
                    self.pos += 1;
                    return Ok((text, Span::new(open.start as usize, self.pos)));
                }
                ']' => depth -= 1,
                _ => {}
            }
            self.pos += c.len_utf8();
        }
        let end = self.src[..self.pos].trim_end().len().max(body_start);
        Err(Diagnostic::error(
            "expected `]` to close the unit",
            Span::point(end),
            "the line ends here",
        )
        .with_secondary(open, "the unit starts here")
        .with_help("a unit is written in brackets on the same line: `param g = 9.81 [m/s^2]`"))
    }
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Zero-width and direction-control characters that would make the source lie about
/// what it contains.
fn is_invisible(c: char) -> bool {
    matches!(c, '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2060}'..='\u{2064}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}')
}
