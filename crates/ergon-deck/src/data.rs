//! The eight simulation-data cards after the title: initial time, final time, print
//! interval, NMAX, algorithm, error print-out control, REL or ABS, largest allowable error.

use ergon_syntax::{suggest, Diagnostic, Expr, ExprKind, Span};

use crate::card_of;
use crate::cards::Card;
use crate::deck::DeckNorm;
use crate::items::{number_value, signed_number};
use crate::reader::{Fatal, Reader};

/// A simulation-data card that was read.
#[derive(Clone)]
pub(crate) struct Datum<T> {
    pub value: T,
    /// The card's text, trimmed, for messages.
    pub text: String,
    pub expr: Expr,
    pub span: Span,
}

/// The simulation data cards; `None` where a card was bad.
pub(crate) struct Data {
    pub t0: Option<Datum<f64>>,
    pub t1: Option<Datum<f64>>,
    pub dt: Option<Datum<f64>>,
    pub nmax: Option<Datum<u32>>,
    pub algorithm: Option<Datum<u8>>,
    pub error_printout: Option<Datum<u8>>,
    pub norm: Option<Datum<DeckNorm>>,
    pub emax: Option<Datum<f64>>,
}

impl<'a> Reader<'a> {
    /// The eight cards after the title.
    pub(crate) fn data(&mut self) -> Result<Data, Fatal> {
        let t0 = self.real("the initial time")?;
        let t1 = self.real("the final time")?;
        let dt = self.real("the print interval")?;
        let nmax = self
            .whole("NMAX, the largest ratio of print interval to integration step")?
            .and_then(|d| self.in_range(d, 1, u32::MAX, "NMAX", "at least 1"));
        let alg = self.whole("the algorithm number (1 to 7)")?;
        let algorithm = alg
            .and_then(|d| self.in_range(d, 1, 7, "algorithm", "1 to 7"))
            .map(narrow);
        let ctl = self.whole("the error print-out control (0 to 4)")?;
        let error_printout = ctl
            .and_then(|d| self.in_range(d, 0, 4, "error print-out control", "0 to 4"))
            .map(narrow);
        let norm = self.norm()?;
        let emax = self.real("the largest allowable error")?;
        let data = Data {
            t0,
            t1,
            dt,
            nmax,
            algorithm,
            error_printout,
            norm,
            emax,
        };
        Ok(data)
    }

    fn data_card(&mut self, what: &str) -> Result<Card<'a>, Fatal> {
        match self.take() {
            Some(c) => Ok(c),
            None => Err(self.ended(what)),
        }
    }

    fn real(&mut self, what: &str) -> Result<Option<Datum<f64>>, Fatal> {
        let card = self.data_card(what)?;
        let Some(tokens) = self.lex(std::slice::from_ref(&card)) else {
            return Ok(None);
        };
        match signed_number(&tokens) {
            Some(expr) => {
                let value = number_value(&expr);
                Ok(Some(Datum {
                    value,
                    text: card.quoted(),
                    expr,
                    span: card.span(),
                }))
            }
            None => {
                self.error(
                    Diagnostic::error(
                        format!(
                            "card {}: expected {what}, a number; found `{}`",
                            card.number,
                            card.quoted()
                        ),
                        card.span(),
                        "not a number",
                    )
                    .with_help(data_order_help()),
                );
                Ok(None)
            }
        }
    }

    fn whole(&mut self, what: &str) -> Result<Option<Datum<u32>>, Fatal> {
        let card = self.data_card(what)?;
        let c = card.compact();
        let digits = c.strip_prefix('+').unwrap_or(&c);
        let parsed = if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
            digits.parse::<u32>().ok()
        } else {
            None
        };
        match parsed {
            Some(value) => Ok(Some(Datum {
                value,
                text: card.quoted(),
                expr: Expr {
                    kind: ExprKind::Number {
                        value: f64::from(value),
                        text: value.to_string(),
                    },
                    span: card.span(),
                },
                span: card.span(),
            })),
            None => {
                self.error(
                    Diagnostic::error(
                        format!(
                            "card {}: expected {what}, a whole number; found `{}`",
                            card.number,
                            card.quoted()
                        ),
                        card.span(),
                        "not a whole number",
                    )
                    .with_help(data_order_help()),
                );
                Ok(None)
            }
        }
    }

    fn in_range(
        &mut self,
        d: Datum<u32>,
        lo: u32,
        hi: u32,
        what: &str,
        range: &str,
    ) -> Option<Datum<u32>> {
        if (lo..=hi).contains(&d.value) {
            return Some(d);
        }
        let n = card_of(self.deck, d.span);
        let mut diag = Diagnostic::error(
            format!("card {n}: {what} {} is out of range", d.value),
            d.span,
            format!("expected {range}"),
        );
        if what == "algorithm" {
            diag = diag.with_help(
                "the algorithms are 1 Runge-Kutta Euler, 2 Niesse, 3 Merson, 4 Tanaka-4, \
                 5 Tanaka-5, 6 Chai, 7 England",
            );
        } else if what == "error print-out control" {
            diag = diag
                .with_help("0 none, 1 or 2 at each solution point, 3 or 4 at the end of the run");
        }
        self.error(diag);
        None
    }

    fn norm(&mut self) -> Result<Option<Datum<DeckNorm>>, Fatal> {
        let card = self.data_card("`REL` or `ABS`")?;
        let c = card.compact();
        let value = match c.as_str() {
            "REL" => DeckNorm::Rel,
            "ABS" => DeckNorm::Abs,
            _ => {
                let help = match suggest(&c, ["REL", "ABS"]) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => "`REL` asks for relative error control, `ABS` for absolute".into(),
                };
                self.error(
                    Diagnostic::error(
                        format!(
                            "card {}: expected `REL` or `ABS`, found `{}`",
                            card.number,
                            card.quoted()
                        ),
                        card.span(),
                        "not an error control",
                    )
                    .with_help(help),
                );
                return Ok(None);
            }
        };
        let name = match value {
            DeckNorm::Rel => "rel",
            DeckNorm::Abs => "abs",
        };
        Ok(Some(Datum {
            value,
            text: card.quoted(),
            expr: Expr {
                kind: ExprKind::Name {
                    ident: ergon_syntax::Ident {
                        name: name.into(),
                        span: card.span(),
                    },
                    primes: 0,
                },
                span: card.span(),
            },
            span: card.span(),
        }))
    }
}

/// The order of the cards after the title, for messages about a data card.
fn data_order_help() -> &'static str {
    "after the title come one card each: initial time, final time, print interval, NMAX, \
     algorithm (1-7), error print-out control (0-4), REL or ABS, largest allowable error"
}

/// A range-checked small number as `u8` (the ranges checked are all below 256).
fn narrow(d: Datum<u32>) -> Datum<u8> {
    Datum {
        value: u8::try_from(d.value).unwrap_or(u8::MAX),
        text: d.text,
        expr: d.expr,
        span: d.span,
    }
}
