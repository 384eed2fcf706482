//! `when CONDITION [for i in a..b]: stop "message"` and `when CONDITION: set NAME = EXPR, ...`,
//! and the interpolations of messages (`{i}`, `{x:.3}`).

use super::{Fail, PResult, Parser};
use crate::ast::{Expr, ExprKind, StmtKind};
use crate::diagnostic::Diagnostic;
use crate::event::{Assignment, EventAction, Message, MessagePart, NumberFormat, When};
use crate::lexer::Tok;
use crate::span::Span;

const WHEN_FORMS: &str =
    "an event is written `when x > xmax: stop \"message\"` or `when x < 0: set x' = -e*x'`";
const FORMAT_HELP: &str =
    "write `{x}` (the shortest exact form), `{x:.3}` (3 decimals) or `{x:.3e}` (scientific, 3 decimals)";

impl Parser<'_> {
    /// `when ...` (the current token is `when`).
    pub(super) fn when_stmt(&mut self) -> PResult<StmtKind> {
        self.advance();
        let condition = self.expr()?;
        let loops = if self.at_word("for") {
            self.loops()?
        } else {
            Vec::new()
        };
        if !self.at(&Tok::Colon) {
            return self.expected(
                "expected `:` and an action after the condition",
                Some(WHEN_FORMS),
            );
        }
        self.advance();
        let action = if self.at_word("stop") {
            self.advance();
            EventAction::Stop(self.message()?)
        } else if self.at_word("warn") {
            self.advance();
            EventAction::Warn(self.message()?)
        } else if self.at_word("set") {
            self.advance();
            let mut items = vec![self.assignment()?];
            while self.at(&Tok::Comma) {
                self.advance();
                items.push(self.assignment()?);
            }
            EventAction::Set(items)
        } else {
            return self.expected(
                "expected `stop`, `warn` or `set` after `:`",
                Some(WHEN_FORMS),
            );
        };
        if self.at_word("for") {
            self.push(
                Diagnostic::error(
                    "the loop of an event comes after its condition",
                    self.tok.span,
                    "a loop here is not read",
                )
                .with_help("write `when x[i] > 1 for i in 1..n: stop \"element {i}\"`"),
            );
            return Err(Fail);
        }
        Ok(StmtKind::When(When {
            condition,
            loops,
            action,
        }))
    }

    /// `NAME = EXPR` of a `set` action.
    fn assignment(&mut self) -> PResult<Assignment> {
        let target = self.expr()?;
        let named = match &target.kind {
            ExprKind::Name { .. } | ExprKind::Index { .. } => true,
            ExprKind::Deriv { arg, .. } => matches!(arg.kind, ExprKind::Index { .. }),
            _ => false,
        };
        if !named {
            self.push(
                Diagnostic::error(
                    "`set` assigns to a coordinate, a velocity or a state",
                    target.span,
                    "not a name",
                )
                .with_help("write `set x = 0`, `set x' = -e*x'` or `set p = 1000`"),
            );
            return Err(Fail);
        }
        self.assign(target.span)?;
        let value = self.expr()?;
        Ok(Assignment { target, value })
    }

    /// The quoted message of `stop`, with its interpolations.
    fn message(&mut self) -> PResult<Message> {
        let Tok::Str(_) = &self.tok.kind else {
            return self.expected(
                "expected a quoted message after `stop`",
                Some("write `stop \"actuator {i} has stroked out\"`"),
            );
        };
        let span = self.tok.span;
        self.advance();
        // Read the source text, not the unescaped value, so interpolations keep their place
        // in the file for later messages.
        let (start, end) = (span.start as usize + 1, span.end as usize - 1);
        let raw = &self.src[start..end];
        let mut parts = Vec::new();
        let mut text = String::new();
        let mut chars = raw.char_indices().peekable();
        let mut failed = false;
        while let Some((i, c)) = chars.next() {
            match c {
                '\\' if matches!(chars.peek(), Some((_, '"' | '\\'))) => {
                    text.push(chars.next().expect("peeked").1);
                }
                '{' if matches!(chars.peek(), Some((_, '{'))) => {
                    chars.next();
                    text.push('{');
                }
                '}' if matches!(chars.peek(), Some((_, '}'))) => {
                    chars.next();
                    text.push('}');
                }
                '}' => {
                    let at = Span::new(start + i, start + i + 1);
                    self.push(
                        Diagnostic::error("a `}` without a `{` in a message", at, "unmatched")
                            .with_help("write `}}` for a brace in the text"),
                    );
                    failed = true;
                }
                '{' => {
                    let Some(close) = raw[i..].find('}').map(|k| i + k) else {
                        let at = Span::new(start + i, end);
                        self.push(
                            Diagnostic::error("a `{` without a `}` in a message", at, "unclosed")
                                .with_help(
                                "close the value with `}`, or write `{{` for a brace in the text",
                            ),
                        );
                        failed = true;
                        break;
                    };
                    while chars.peek().is_some_and(|&(k, _)| k <= close) {
                        chars.next();
                    }
                    if !text.is_empty() {
                        parts.push(MessagePart::Text(std::mem::take(&mut text)));
                    }
                    match self.interpolation(start + i, start + close) {
                        Some(part) => parts.push(part),
                        None => failed = true,
                    }
                }
                c => text.push(c),
            }
        }
        if failed {
            return Err(Fail);
        }
        if !text.is_empty() {
            parts.push(MessagePart::Text(text));
        }
        Ok(Message { parts, span })
    }

    /// `{EXPR}` or `{EXPR:FORMAT}` between the byte offsets of its braces.
    fn interpolation(&mut self, open: usize, close: usize) -> Option<MessagePart> {
        let span = Span::new(open, close + 1);
        let inner = &self.src[open + 1..close];
        let (expr_text, spec) = match inner.find(':') {
            Some(k) => (&inner[..k], Some((&inner[k + 1..], open + 1 + k))),
            None => (inner, None),
        };
        if expr_text.trim().is_empty() {
            self.push(
                Diagnostic::error("an empty `{}` in a message", span, "no value inside")
                    .with_help(format!("a value goes inside the braces: {FORMAT_HELP}")),
            );
            return None;
        }
        let format = match spec {
            None => NumberFormat::Shortest,
            Some((s, at)) => match number_format(s) {
                Some(f) => f,
                None => {
                    self.push(
                        Diagnostic::error(
                            format!("unknown number format `{s}` in a message"),
                            Span::new(at, close),
                            "not a format",
                        )
                        .with_help(FORMAT_HELP),
                    );
                    return None;
                }
            },
        };
        let expr = self.embedded_expr(open + 1, expr_text)?;
        Some(MessagePart::Value { expr, format, span })
    }

    /// Parses `text`, found at byte `offset` of the file, as one expression whose spans point
    /// into the file.
    fn embedded_expr(&mut self, offset: usize, text: &str) -> Option<Expr> {
        // Blanks in front put every span where the text really is.
        let padded = format!("{}{text}", " ".repeat(offset));
        match Parser::new(&padded).parse_single_expr() {
            Ok(e) => Some(e),
            Err(diags) => {
                for mut d in diags {
                    // The padded text ends where the value does, not the file.
                    let l = &mut d.primary;
                    if l.message == "the file ends here" || l.message == "the line ends here" {
                        l.message = "the value ends here".into();
                    }
                    self.push(d);
                }
                None
            }
        }
    }
}

/// `.3` or `.3e` (up to 17 decimals).
fn number_format(spec: &str) -> Option<NumberFormat> {
    let digits = spec.strip_prefix('.')?;
    let (digits, scientific) = match digits.strip_suffix('e') {
        Some(d) => (d, true),
        None => (digits, false),
    };
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let n: u8 = digits.parse().ok().filter(|&n| n <= 17)?;
    Some(if scientific {
        NumberFormat::Scientific(n)
    } else {
        NumberFormat::Fixed(n)
    })
}
