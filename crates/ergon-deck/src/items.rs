//! The cards inside the force, constant, initial-condition and print sections: one
//! statement per card, checked card by card (a bad card is reported and skipped).

use ergon_syntax::{suggest, Diagnostic, Expr, ExprKind, Span, UnaryOp};

use crate::card_of;
use crate::cards::Card;
use crate::deck::{PrintItem, PrintWhat};
use crate::expr::{check_parens, parse_expr, Uses};
use crate::lex::{Tok, Token};
use crate::names::{classify, fortran, NameKind};
use crate::reader::{Force, Reader, Value};

impl Reader<'_> {
    /// The force cards `F(Qi)=expression`; a second force on a coordinate is an error.
    pub(crate) fn forces(&mut self, body: &[Card<'_>]) -> Vec<Force> {
        let mut out: Vec<Force> = Vec::new();
        for card in body {
            let Some(tokens) = self.lex(std::slice::from_ref(card)) else {
                continue;
            };
            let n = card.number;
            let form = match tokens.as_slice() {
                [Token {
                    tok: Tok::Ident(f), ..
                }, Token {
                    tok: Tok::LParen, ..
                }, Token {
                    tok: Tok::Ident(q),
                    span: qs,
                }, Token {
                    tok: Tok::RParen,
                    span: close,
                }, Token {
                    tok: Tok::Assign, ..
                }, rest @ ..]
                    if f == "F" =>
                {
                    Some((q.clone(), *qs, *close, rest))
                }
                _ => None,
            };
            let Some((q, q_span, close, rest)) = form else {
                self.error(
                    Diagnostic::error(
                        format!("card {n}: a force card is written `F(Qi)=expression`"),
                        card.span(),
                        "not a force card",
                    )
                    .with_help("for example `F(Q1)=-A*SIGN(1.0,DQ1DT)`; `F(Q1)=0.0` for none"),
                );
                continue;
            };
            let head = tokens[0].span.to(close);
            let NameKind::Position(coord) = classify(&q) else {
                self.error(
                    Diagnostic::error(
                        format!("card {n}: force on `{q}`, which is not a coordinate"),
                        q_span,
                        "not a coordinate",
                    )
                    .with_help("forces act on the coordinates `Q` or `Q0` to `Q9`: `F(Q1)=...`"),
                );
                continue;
            };
            self.attempted_forces.push(coord);
            if rest.is_empty() {
                self.error(
                    Diagnostic::error(
                        format!("card {n}: the force on `{q}` has no expression after `=`"),
                        card.span(),
                        "nothing after `=`",
                    )
                    .with_help(format!("write `F({q})=0.0` if there is no force")),
                );
                continue;
            }
            if let Some(first) = out.iter().find(|f| f.coord == coord) {
                let first_n = card_of(self.deck, first.card);
                let first_span = first.head;
                self.error(
                    Diagnostic::error(
                        format!("card {n}: a second force on `{q}`"),
                        head,
                        "second force",
                    )
                    .with_secondary(first_span, format!("first force, on card {first_n}"))
                    .with_help("put the whole force on one card"),
                );
                continue;
            }
            let what = format!("the force on {q}");
            let mut uses = Uses::default();
            let parsed = check_parens(self.deck, &tokens, &what)
                .and_then(|()| parse_expr(self.deck, rest, &what, &mut uses));
            match parsed {
                Ok(value) => out.push(Force {
                    coord,
                    coord_span: q_span,
                    head,
                    card: card.span(),
                    value,
                    uses,
                }),
                Err(d) => self.error(d),
            }
        }
        out
    }

    /// Constant cards (`constants`) or initial-condition cards: `NAME=number`.
    pub(crate) fn values(&mut self, body: &[Card<'_>], constants: bool) -> Vec<Value> {
        let mut out: Vec<Value> = Vec::new();
        for card in body {
            let Some(tokens) = self.lex(std::slice::from_ref(card)) else {
                if let Some((name, _)) = card.compact().split_once('=') {
                    self.attempted.push(name.to_string());
                }
                continue;
            };
            let n = card.number;
            let form = match tokens.as_slice() {
                [Token {
                    tok: Tok::Ident(name),
                    span,
                }, Token {
                    tok: Tok::Assign, ..
                }, rest @ ..] => Some((name.clone(), *span, rest)),
                _ => None,
            };
            let Some((name, name_span, rest)) = form else {
                let form = if constants {
                    "a constant card is written `NAME=value`"
                } else {
                    "an initial-condition card is written `Qi=value` or `DQiDT=value`"
                };
                self.error(Diagnostic::error(
                    format!("card {n}: {form}"),
                    card.span(),
                    "not understood",
                ));
                continue;
            };
            let kind = classify(&name);
            let problem = match (&kind, constants) {
                (NameKind::Time, true) => Some(("`T` is time", None)),
                (NameKind::Position(_) | NameKind::Velocity(_), true) => Some((
                    "a coordinate or a velocity",
                    Some("initial conditions go after `END OF CONSTANTS`"),
                )),
                (NameKind::Constant, true) if fortran(&name).is_some() => Some((
                    "the name of a Fortran function",
                    Some("choose another name for the constant"),
                )),
                (NameKind::Time | NameKind::Constant, false) => Some((
                    "not a coordinate or a velocity",
                    Some(
                        "initial conditions are `Qi=value` (position) or `DQiDT=value` (velocity)",
                    ),
                )),
                _ => None,
            };
            if let Some((label, help)) = problem {
                let what = if constants {
                    "be a constant"
                } else {
                    "be given an initial condition"
                };
                let mut d = Diagnostic::error(
                    format!("card {n}: `{name}` cannot {what}"),
                    name_span,
                    label,
                );
                if let Some(h) = help {
                    d = d.with_help(h);
                }
                self.error(d);
                continue;
            }
            self.attempted.push(name.clone());
            let Some(value) = signed_number(rest) else {
                let found = rest
                    .first()
                    .map_or_else(|| "nothing".to_string(), |t| t.tok.describe());
                let span = match (rest.first(), rest.last()) {
                    (Some(a), Some(b)) => a.span.to(b.span),
                    _ => Span::point(card.span().end as usize),
                };
                self.error(
                    Diagnostic::error(
                        format!("card {n}: expected a number after `{name}=`, found {found}"),
                        span,
                        "not a number",
                    )
                    .with_help("the value is a number such as `1.0`, `-2.5`, `.5` or `1.0E-05`"),
                );
                continue;
            };
            if let Some(first) = out.iter().find(|v| v.name == name) {
                let first_n = card_of(self.deck, first.card);
                let first_span = first.card;
                let what = if constants {
                    "constant"
                } else {
                    "initial condition"
                };
                self.error(
                    Diagnostic::error(
                        format!("card {n}: `{name}` is given twice"),
                        name_span,
                        format!("second {what}"),
                    )
                    .with_secondary(first_span, format!("first given on card {first_n}")),
                );
                continue;
            }
            out.push(Value {
                name,
                name_span,
                value,
                card: card.span(),
            });
        }
        out
    }

    /// The print-list cards: `T`, `Qi` or `DQiDT`, each at most once.
    pub(crate) fn print_list(&mut self, body: &[Card<'_>]) -> Vec<PrintItem> {
        let mut items: Vec<PrintItem> = Vec::new();
        for card in body {
            let name = card.compact();
            let n = card.number;
            let what = match classify(&name) {
                NameKind::Time => PrintWhat::Time,
                NameKind::Position(c) => PrintWhat::Position(c.name()),
                NameKind::Velocity(c) => PrintWhat::Velocity(c.name()),
                NameKind::Constant => {
                    let mut d = Diagnostic::error(
                        format!("card {n}: `{name}` is not a print item"),
                        card.span(),
                        "not T, a coordinate or a velocity",
                    );
                    let cands = ["T", "Q", "DQDT"];
                    let like = suggest(&name, cands).map(str::to_string).or_else(|| {
                        // `DQ1TD` and the like: a velocity with the letters mixed up.
                        name.chars()
                            .find(|c| c.is_ascii_digit())
                            .map(|d| format!("DQ{d}DT"))
                            .filter(|v| suggest(&name, [v.as_str()]).is_some())
                    });
                    d = d.with_help(match like {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => "print items are `T`, `Qi` or `DQiDT`, one per card".into(),
                    });
                    self.error(d);
                    continue;
                }
            };
            if let Some(first) = items.iter().find(|i| i.name == name) {
                let first_n = card_of(self.deck, first.span);
                let first_span = first.span;
                self.error(
                    Diagnostic::error(
                        format!("card {n}: `{name}` is in the print list twice"),
                        card.span(),
                        "second time",
                    )
                    .with_secondary(first_span, format!("first on card {first_n}")),
                );
                continue;
            }
            items.push(PrintItem {
                name,
                what,
                span: card.span(),
            });
        }
        items
    }
}

/// `number`, `-number` or `+number` as an expression.
pub(crate) fn signed_number(tokens: &[Token]) -> Option<Expr> {
    let number = |t: &Token| match &t.tok {
        Tok::Number { text, value } => Some(Expr {
            kind: ExprKind::Number {
                value: *value,
                text: text.clone(),
            },
            span: t.span,
        }),
        _ => None,
    };
    match tokens {
        [n] => number(n),
        [sign, n] => {
            let op = match sign.tok {
                Tok::Minus => UnaryOp::Neg,
                Tok::Plus => UnaryOp::Plus,
                _ => return None,
            };
            let arg = number(n)?;
            Some(Expr {
                span: sign.span.to(arg.span),
                kind: ExprKind::Unary {
                    op,
                    arg: Box::new(arg),
                },
            })
        }
        _ => None,
    }
}

/// The value of an expression made by [`signed_number`].
pub(crate) fn number_value(e: &Expr) -> f64 {
    match &e.kind {
        ExprKind::Number { value, .. } => *value,
        ExprKind::Unary {
            op: UnaryOp::Neg,
            arg,
        } => -number_value(arg),
        ExprKind::Unary { arg, .. } => number_value(arg),
        _ => f64::NAN,
    }
}
