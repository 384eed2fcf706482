//! Fortran expressions of the energy, force and data cards, parsed straight into the
//! `.erg` syntax tree, with the names translated (`T` → `t`, `DQ1DT` → `Q1'`, renamed
//! constants) and the Fortran functions written as `.erg` ones.
//!
//! Precedence follows the `.erg` parser, so that the printed model parses back to the
//! same tree: `**` (right-associative, its exponent may carry a sign), then unary `-`/`+`,
//! then `* /`, then `+ -`. Fortran puts unary minus at the level of binary minus
//! (`-A*B` is `-(A*B)`), but negation commutes exactly with `*` and `/` in floating
//! point, so both readings give the same numbers and the same derivatives.

use ergon_syntax::{suggest, BinOp, Diagnostic, Expr, ExprKind, Ident, Span, UnaryOp};

use crate::card_of;
use crate::lex::{Tok, Token};
use crate::names::{arity, classify, fortran, model_constant_name, CoordId, Fortran, NameKind};

/// Parentheses deeper than this are reported rather than risking the stack.
const MAX_NESTING: u32 = 200;
/// Deepest tree accepted; below the `.erg` parser's own limit, so a converted model
/// always parses back.
const MAX_DEPTH: u32 = 500;

/// The names an expression uses, with where each use is written.
#[derive(Clone, Debug, Default)]
pub(crate) struct Uses {
    /// Coordinates, as positions or velocities.
    pub coords: Vec<(CoordId, Span)>,
    /// Constants, by their deck names.
    pub constants: Vec<(String, Span)>,
}

/// Checks that the parentheses of a statement balance; the error points at the
/// parenthesis without a partner.
pub(crate) fn check_parens(deck: &str, tokens: &[Token], what: &str) -> Result<(), Diagnostic> {
    let mut open: Vec<Span> = Vec::new();
    for t in tokens {
        match t.tok {
            Tok::LParen => open.push(t.span),
            Tok::RParen if open.pop().is_none() => {
                return Err(Diagnostic::error(
                    format!("card {}: unbalanced parentheses", card_of(deck, t.span)),
                    t.span,
                    "this `)` has no matching `(`",
                ));
            }
            _ => {}
        }
    }
    match open.first() {
        Some(&span) => Err(Diagnostic::error(
            format!("card {}: unbalanced parentheses", card_of(deck, span)),
            span,
            "this `(` is never closed",
        )
        .with_help(format!("every `(` needs a `)` before the end of {what}"))),
        None => Ok(()),
    }
}

/// Parses `tokens` (not empty) as one whole expression. `what` names the statement in
/// messages ("the kinetic energy").
pub(crate) fn parse_expr(
    deck: &str,
    tokens: &[Token],
    what: &str,
    uses: &mut Uses,
) -> Result<Expr, Diagnostic> {
    let mut p = Parser {
        deck,
        toks: tokens,
        pos: 0,
        nesting: 0,
        what,
        uses,
    };
    let e = p.sum()?;
    if let Some(t) = p.toks.get(p.pos) {
        let help = matches!(t.tok, Tok::Ident(_) | Tok::Number { .. } | Tok::LParen)
            .then_some("to multiply, write `*`");
        let mut d = Diagnostic::error(
            format!(
                "card {}: expected an operator, found {}",
                card_of(deck, t.span),
                t.tok.describe()
            ),
            t.span,
            "expected `+ - * / **` or the end of the statement",
        );
        if let Some(h) = help {
            d = d.with_help(h);
        }
        return Err(d);
    }
    Ok(e.expr)
}

/// An expression and the depth of its tree.
struct Node {
    expr: Expr,
    depth: u32,
}

struct Parser<'a, 'u> {
    deck: &'a str,
    toks: &'a [Token],
    pos: usize,
    nesting: u32,
    what: &'a str,
    uses: &'u mut Uses,
}

type R<T> = Result<T, Diagnostic>;

fn node(kind: ExprKind, span: Span, depth: u32) -> Node {
    Node {
        expr: Expr { kind, span },
        depth,
    }
}

fn binary(op: BinOp, lhs: Expr, rhs: Expr, span: Span) -> Expr {
    Expr {
        kind: ExprKind::Binary {
            op,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        },
        span,
    }
}

fn call(name: &str, args: Vec<Expr>, span: Span) -> Expr {
    Expr {
        kind: ExprKind::Call {
            func: Ident {
                name: name.to_string(),
                span,
            },
            args,
        },
        span,
    }
}

impl Parser<'_, '_> {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.tok)
    }

    fn card(&self, span: Span) -> usize {
        card_of(self.deck, span)
    }

    fn combine(&self, op: BinOp, lhs: Node, rhs: Node) -> R<Node> {
        let depth = 1 + lhs.depth.max(rhs.depth);
        let span = lhs.expr.span.to(rhs.expr.span);
        if depth > MAX_DEPTH {
            return Err(Diagnostic::error(
                format!("card {}: expression too long", self.card(span)),
                rhs.expr.span,
                format!("more than {MAX_DEPTH} operators deep"),
            )
            .with_help("split the statement into shorter terms"));
        }
        Ok(Node {
            expr: binary(op, lhs.expr, rhs.expr, span),
            depth,
        })
    }

    fn sum(&mut self) -> R<Node> {
        let mut lhs = self.product()?;
        while let Some(op) = match self.peek() {
            Some(Tok::Plus) => Some(BinOp::Add),
            Some(Tok::Minus) => Some(BinOp::Sub),
            _ => None,
        } {
            self.pos += 1;
            let rhs = self.product()?;
            lhs = self.combine(op, lhs, rhs)?;
        }
        Ok(lhs)
    }

    fn product(&mut self) -> R<Node> {
        let mut lhs = self.unary()?;
        while let Some(op) = match self.peek() {
            Some(Tok::Star) => Some(BinOp::Mul),
            Some(Tok::Slash) => Some(BinOp::Div),
            _ => None,
        } {
            self.pos += 1;
            let rhs = self.unary()?;
            lhs = self.combine(op, lhs, rhs)?;
        }
        Ok(lhs)
    }

    fn enter(&mut self, span: Span) -> R<()> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(Diagnostic::error(
                format!("card {}: expression nested too deeply", self.card(span)),
                span,
                format!("more than {MAX_NESTING} levels deep"),
            ));
        }
        Ok(())
    }

    fn unary(&mut self) -> R<Node> {
        let op = match self.peek() {
            Some(Tok::Minus) => UnaryOp::Neg,
            Some(Tok::Plus) => UnaryOp::Plus,
            _ => return self.power(),
        };
        let span = self.toks[self.pos].span;
        self.pos += 1;
        self.enter(span)?;
        let arg = self.unary()?;
        self.nesting -= 1;
        let whole = span.to(arg.expr.span);
        Ok(node(
            ExprKind::Unary {
                op,
                arg: Box::new(arg.expr),
            },
            whole,
            arg.depth + 1,
        ))
    }

    fn power(&mut self) -> R<Node> {
        let base = self.atom()?;
        if self.peek() != Some(&Tok::Power) {
            return Ok(base);
        }
        let span = self.toks[self.pos].span;
        self.pos += 1;
        self.enter(span)?;
        let exponent = self.unary()?;
        self.nesting -= 1;
        self.combine(BinOp::Pow, base, exponent)
    }

    /// "expected an expression" at the current token, or after the last one.
    fn expected_expr(&self) -> Diagnostic {
        match self.toks.get(self.pos) {
            Some(t) => {
                let after = match self.pos.checked_sub(1) {
                    Some(i) => format!(" after {}", self.toks[i].tok.describe()),
                    None => String::new(),
                };
                Diagnostic::error(
                    format!(
                        "card {}: expected an expression{after}, found {}",
                        self.card(t.span),
                        t.tok.describe()
                    ),
                    t.span,
                    "expected a number, a name or `(`",
                )
            }
            None => {
                let last = self.toks.last().map(|t| (t.span, t.tok.describe()));
                let (span, after) = last.unwrap_or_default();
                let point = Span::point(span.end as usize);
                Diagnostic::error(
                    format!("card {}: {} ends after {after}", self.card(span), self.what),
                    point,
                    "expected an expression here",
                )
            }
        }
    }

    fn atom(&mut self) -> R<Node> {
        let Some(t) = self.toks.get(self.pos) else {
            return Err(self.expected_expr());
        };
        let span = t.span;
        match &t.tok {
            Tok::Number { text, value } => {
                self.pos += 1;
                Ok(node(
                    ExprKind::Number {
                        value: *value,
                        text: text.clone(),
                    },
                    span,
                    1,
                ))
            }
            Tok::Ident(name) => {
                let name = name.clone();
                self.pos += 1;
                if self.peek() == Some(&Tok::LParen) {
                    return self.call(&name, span);
                }
                Ok(node(self.name(&name, span), span, 1))
            }
            Tok::LParen => {
                self.pos += 1;
                self.enter(span)?;
                let mut inner = self.sum()?;
                self.nesting -= 1;
                match self.toks.get(self.pos) {
                    Some(Token {
                        tok: Tok::RParen,
                        span: close,
                    }) => {
                        inner.expr.span = span.to(*close);
                        self.pos += 1;
                        Ok(inner)
                    }
                    _ => Err(Diagnostic::error(
                        format!("card {}: unbalanced parentheses", self.card(span)),
                        span,
                        "this `(` is never closed",
                    )),
                }
            }
            _ => Err(self.expected_expr()),
        }
    }

    /// A name in an expression, translated.
    fn name(&mut self, name: &str, span: Span) -> ExprKind {
        let (model, primes) = match classify(name) {
            NameKind::Time => ("t".to_string(), 0),
            NameKind::Position(c) => {
                self.uses.coords.push((c, span));
                (c.name(), 0)
            }
            NameKind::Velocity(c) => {
                self.uses.coords.push((c, span));
                (c.name(), 1)
            }
            NameKind::Constant => {
                self.uses.constants.push((name.to_string(), span));
                (model_constant_name(name).0, 0)
            }
        };
        ExprKind::Name {
            ident: Ident { name: model, span },
            primes,
        }
    }

    /// `NAME(args)`; the `(` is the current token.
    fn call(&mut self, name: &str, name_span: Span) -> R<Node> {
        let n = self.card(name_span);
        let Some(f) = fortran(name) else {
            let d = if classify(name) == NameKind::Constant {
                let names = crate::names::FUNCTIONS.iter().map(|(n, _)| *n);
                let help = match suggest(name, names) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => format!(
                        "the functions are {}; to multiply, write `*` before `(`",
                        crate::names::FUNCTIONS
                            .iter()
                            .map(|(n, _)| *n)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                };
                Diagnostic::error(
                    format!("card {n}: unknown function `{name}`"),
                    name_span,
                    "not a function",
                )
                .with_help(help)
            } else {
                Diagnostic::error(
                    format!("card {n}: `{name}` is followed by `(`, but it is not a function"),
                    name_span,
                    "a variable, not a function",
                )
                .with_help(format!("to multiply, write `{name}*(`"))
            };
            return Err(d);
        };
        let open = self.toks[self.pos].span;
        self.pos += 1;
        self.enter(open)?;
        let mut args: Vec<Node> = Vec::new();
        if self.peek() != Some(&Tok::RParen) {
            args.push(self.sum()?);
            while self.peek() == Some(&Tok::Comma) {
                self.pos += 1;
                args.push(self.sum()?);
            }
        }
        self.nesting -= 1;
        let close = match self.toks.get(self.pos) {
            Some(Token {
                tok: Tok::RParen,
                span,
            }) => *span,
            Some(t) => {
                return Err(Diagnostic::error(
                    format!(
                        "card {}: expected `,` or `)` in the arguments of `{name}`, found {}",
                        self.card(t.span),
                        t.tok.describe()
                    ),
                    t.span,
                    "expected `,` or `)`",
                )
                .with_secondary(open, "the arguments start here"))
            }
            None => {
                return Err(Diagnostic::error(
                    format!("card {n}: unbalanced parentheses"),
                    open,
                    "this `(` is never closed",
                ))
            }
        };
        self.pos += 1;
        let span = name_span.to(close);
        let (want, at_least) = arity(f);
        if args.len() != want && !(at_least && args.len() > want) {
            let count = |k: usize| {
                if k == 1 {
                    "1 argument".to_string()
                } else {
                    format!("{k} arguments")
                }
            };
            let wanted = if at_least {
                format!("at least {}", count(want))
            } else {
                count(want)
            };
            let given = args.len();
            return Err(Diagnostic::error(
                format!(
                    "card {n}: `{name}` takes {wanted}, but {given} {} given",
                    if given == 1 { "was" } else { "were" }
                ),
                span,
                format!("expected {wanted}"),
            ));
        }
        let depth = 3 + args.iter().map(|a| a.depth).max().unwrap_or(0);
        let mut args: Vec<Expr> = args.into_iter().map(|a| a.expr).collect();
        let expr = match f {
            Fortran::Same(g, _) | Fortran::Extremum(g) => call(g, args, span),
            Fortran::Log10 => {
                let ten = Expr {
                    kind: ExprKind::Number {
                        value: 10.0,
                        text: "10".into(),
                    },
                    span,
                };
                binary(
                    BinOp::Div,
                    call("log", args, span),
                    call("log", vec![ten], span),
                    span,
                )
            }
            Fortran::Mod => {
                // The arity check above guarantees two arguments.
                let (Some(b), Some(a)) = (args.pop(), args.pop()) else {
                    return Err(Diagnostic::error(
                        format!("card {n}: `MOD` takes 2 arguments"),
                        span,
                        "expected 2 arguments",
                    ));
                };
                let quotient = binary(BinOp::Div, a.clone(), b.clone(), span);
                let whole = call("aint", vec![quotient], span);
                binary(BinOp::Sub, a, binary(BinOp::Mul, b, whole, span), span)
            }
        };
        if depth > MAX_DEPTH {
            return Err(Diagnostic::error(
                format!("card {n}: expression too long"),
                span,
                format!("more than {MAX_DEPTH} operators deep"),
            ));
        }
        Ok(Node { expr, depth })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cards::split_cards;
    use crate::lex::lex;

    fn parse(text: &str) -> Result<(String, Uses), String> {
        let cards = split_cards(text);
        let toks = lex(text, &cards).map_err(|d| d.message)?;
        check_parens(text, &toks, "the statement").map_err(|d| d.message)?;
        let mut uses = Uses::default();
        parse_expr(text, &toks, "the statement", &mut uses)
            .map(|e| (e.sexpr(), uses))
            .map_err(|d| d.message)
    }

    fn sx(text: &str) -> String {
        parse(text).unwrap().0
    }

    #[test]
    fn precedence_matches_erg() {
        assert_eq!(sx(".5*M1*DQ1DT**2"), "(* (* .5 M1) (^ Q1' 2))");
        assert_eq!(sx("-A**2"), "(- (^ A 2))");
        assert_eq!(sx("2**-1"), "(^ 2 (- 1))");
        assert_eq!(sx("A**B**C"), "(^ A (^ B C))");
        assert_eq!(sx("A-B-C"), "(- (- A B) C)");
        assert_eq!(
            sx("(-A/P)*T-A*AINT(T/P)"),
            "(- (* (/ (- A) P_) t) (* A (aint (/ t P_))))"
        );
    }

    #[test]
    fn names_are_translated_and_recorded() {
        let (s, uses) = parse("L*DQ1DT+Q2*T").unwrap();
        assert_eq!(s, "(+ (* L_ Q1') (* Q2 t))");
        assert_eq!(uses.constants.len(), 1);
        assert_eq!(uses.constants[0].0, "L");
        let coords: Vec<String> = uses.coords.iter().map(|c| c.0.name()).collect();
        assert_eq!(coords, ["Q1", "Q2"]);
    }

    #[test]
    fn fortran_functions() {
        assert_eq!(sx("ALOG10(X)"), "(/ (log X) (log 10))");
        assert_eq!(sx("MOD(T,P1)"), "(- t (* P1 (aint (/ t P1))))");
        assert_eq!(sx("AMAX1(A,B,C)"), "(max A B C)");
        assert_eq!(sx("SIGN(1.0,DQ1DT)"), "(sign 1.0 Q1')");
        assert_eq!(sx("ALOG(X)"), "(log X)");
    }

    #[test]
    fn errors() {
        assert_eq!(
            parse("SINE(Q1)").unwrap_err(),
            "card 1: unknown function `SINE`"
        );
        assert_eq!(
            parse("SIGN(Q1)").unwrap_err(),
            "card 1: `SIGN` takes 2 arguments, but 1 was given"
        );
        assert_eq!(
            parse("AMAX1(Q1)").unwrap_err(),
            "card 1: `AMAX1` takes at least 2 arguments, but 1 was given"
        );
        assert_eq!(
            parse("A*(B+C").unwrap_err(),
            "card 1: unbalanced parentheses"
        );
        assert_eq!(
            parse("A)+(B").unwrap_err(),
            "card 1: unbalanced parentheses"
        );
        assert_eq!(
            parse("A*\n").unwrap_err(),
            "card 1: the statement ends after `*`"
        );
        assert_eq!(
            parse("A=B").unwrap_err(),
            "card 1: expected an operator, found `=`"
        );
        assert_eq!(
            parse("A+*B").unwrap_err(),
            "card 1: expected an expression after `+`, found `*`"
        );
        assert!(parse("Q1(A)").unwrap_err().contains("not a function"));
    }

    #[test]
    fn deep_input_is_an_error_not_a_crash() {
        let deep = format!("{}A{}", "(".repeat(5000), ")".repeat(5000));
        assert!(parse(&deep).unwrap_err().contains("nested too deeply"));
        let long = vec!["A"; 5000].join("+");
        assert!(parse(&long).unwrap_err().contains("too long"));
        let minus = format!("{}A", "-".repeat(5000));
        assert!(parse(&minus).unwrap_err().contains("nested too deeply"));
    }
}
