//! Expressions by precedence climbing.
//!
//! Binding powers, loosest first: `or` (1,2), `and` (3,4), prefix `not` (5),
//! comparisons (7,8, not chainable), `+ -` (9,10), `* /` (11,12), prefix `- +` (13),
//! `^` (16,15: right-associative, and its right operand may start with a unary minus,
//! so `2^-1` works while `-x^2` is `-(x^2)`).

use super::{is_keyword, Fail, PResult, Parser};
use crate::ast::{BinOp, Expr, ExprKind, Ident, IndexRange, UnaryOp};
use crate::diagnostic::Diagnostic;
use crate::lexer::Tok;
use crate::span::Span;

/// Deeper nesting than this is reported rather than risking the stack.
const MAX_NESTING: u32 = 256;
/// Longest operator chain (tree depth) accepted; far beyond hand-written models.
const MAX_TREE_DEPTH: u32 = 1000;
const NOT_BP: u8 = 5;
const UNARY_BP: u8 = 13;

impl Parser<'_> {
    /// A whole expression.
    pub(super) fn expr(&mut self) -> PResult<Expr> {
        self.expr_bp(0)
    }

    fn infix(&self) -> Option<(BinOp, u8, u8)> {
        let op = match self.tok.kind {
            Tok::Plus => BinOp::Add,
            Tok::Minus => BinOp::Sub,
            Tok::Star => BinOp::Mul,
            Tok::Slash => BinOp::Div,
            Tok::Caret => BinOp::Pow,
            Tok::Lt => BinOp::Lt,
            Tok::Le => BinOp::Le,
            Tok::Gt => BinOp::Gt,
            Tok::Ge => BinOp::Ge,
            Tok::EqEq => BinOp::Eq,
            Tok::Ne => BinOp::Ne,
            Tok::Ident if self.tok_text() == "and" => BinOp::And,
            Tok::Ident if self.tok_text() == "or" => BinOp::Or,
            _ => return None,
        };
        let (l, r) = match op {
            BinOp::Or => (1, 2),
            BinOp::And => (3, 4),
            BinOp::Add | BinOp::Sub => (9, 10),
            BinOp::Mul | BinOp::Div => (11, 12),
            BinOp::Pow => (16, 15),
            _ => (7, 8),
        };
        Some((op, l, r))
    }

    fn expr_bp(&mut self, min_bp: u8) -> PResult<Expr> {
        if self.nesting >= MAX_NESTING {
            self.push(
                Diagnostic::error(
                    "expression nested too deeply",
                    self.tok.span,
                    format!("more than {MAX_NESTING} levels deep"),
                )
                .with_help("split the expression with `let` definitions"),
            );
            return Err(Fail);
        }
        self.nesting += 1;
        self.tree_depth += 1;
        let mut chain = 0;
        let result = self.expr_bp_inner(min_bp, &mut chain);
        self.nesting -= 1;
        self.tree_depth -= 1 + chain;
        result
    }

    /// `chain` counts the operators folded into the left operand, each a tree level.
    fn expr_bp_inner(&mut self, min_bp: u8, chain: &mut u32) -> PResult<Expr> {
        let mut lhs = self.prefix()?;
        let mut last_comparison: Option<Span> = None;
        loop {
            if self.at(&Tok::Prime) {
                return self.stray_prime(&lhs);
            }
            let Some((op, l_bp, r_bp)) = self.infix() else {
                break;
            };
            if l_bp < min_bp {
                break;
            }
            let op_span = self.tok.span;
            if op.is_comparison() {
                if let Some(first) = last_comparison {
                    self.push(
                        Diagnostic::error(
                            "comparisons cannot be chained",
                            op_span,
                            "second comparison",
                        )
                        .with_secondary(first, "first comparison")
                        .with_help("write `a < b and b < c` to test both"),
                    );
                    return Err(Fail);
                }
                last_comparison = Some(op_span);
            }
            if self.tree_depth >= MAX_TREE_DEPTH {
                self.push(
                    Diagnostic::error(
                        "expression too long",
                        op_span,
                        format!("more than {MAX_TREE_DEPTH} operators"),
                    )
                    .with_help("split the expression with `let` definitions"),
                );
                return Err(Fail);
            }
            *chain += 1;
            self.tree_depth += 1;
            self.advance();
            let rhs = self.expr_bp(r_bp)?;
            let span = lhs.span.to(rhs.span);
            lhs = Expr {
                kind: ExprKind::Binary {
                    op,
                    lhs: Box::new(lhs),
                    rhs: Box::new(rhs),
                },
                span,
            };
        }
        Ok(lhs)
    }

    fn stray_prime<T>(&mut self, lhs: &Expr) -> PResult<T> {
        let span = self.tok.span;
        let diag = match &lhs.kind {
            ExprKind::Name { ident, .. } => Diagnostic::error(
                "`'` must directly follow the name",
                span,
                "space before `'`",
            )
            .with_help(format!("write `{}'` with no space", ident.name)),
            _ => Diagnostic::error(
                "a time derivative `'` can only follow a name",
                span,
                "this `'` follows an expression",
            )
            .with_help("name the expression with `let s = ...` and write `s'`"),
        };
        self.push(diag);
        Err(Fail)
    }

    /// What can start an expression: literals, names, calls, groups, prefix operators.
    fn prefix(&mut self) -> PResult<Expr> {
        let start = self.tok.span;
        match &self.tok.kind {
            Tok::Number => {
                let text = self.tok_text().to_string();
                // The lexer only yields finite, parseable numbers.
                let value = text.parse().unwrap_or(f64::NAN);
                self.advance();
                Ok(Expr {
                    kind: ExprKind::Number { value, text },
                    span: start,
                })
            }
            Tok::Ident => match self.tok_text() {
                "if" => self.if_expr(),
                "not" => self.unary(UnaryOp::Not, NOT_BP),
                "then" | "else" | "and" | "or" => self.expected_expr(None),
                word if is_keyword(word) => {
                    let help = format!("`{word}` is a keyword and cannot be a name");
                    self.expected_expr(Some(&help))
                }
                _ => self.name_expr(),
            },
            Tok::Str(text) => {
                let kind = ExprKind::Str(text.clone());
                self.advance();
                Ok(Expr { kind, span: start })
            }
            Tok::Minus => self.unary(UnaryOp::Neg, UNARY_BP),
            Tok::Plus => self.unary(UnaryOp::Plus, UNARY_BP),
            Tok::LParen => {
                self.depth += 1;
                self.advance();
                let mut inner = self.expr()?;
                let close = self.close(Tok::RParen, start)?;
                inner.span = start.to(close);
                Ok(inner)
            }
            Tok::LBracket => {
                self.depth += 1;
                self.advance();
                let (items, close) = self.list(Tok::RBracket, start)?;
                Ok(Expr {
                    kind: ExprKind::Vector(items),
                    span: start.to(close),
                })
            }
            Tok::DotDot => {
                self.push(
                    Diagnostic::error("a range needs a first value", start, "before `..`")
                        .with_help(
                            "ranges are written `a..b`, in declarations (`coord x[1..n]`) and loops (`for i in 1..n`)",
                        ),
                );
                Err(Fail)
            }
            _ => self.expected_expr(None),
        }
    }

    fn expected_expr<T>(&mut self, help: Option<&str>) -> PResult<T> {
        let message = match self.prev {
            Some(prev) => format!("expected an expression after `{}`", self.text(prev)),
            None => "expected an expression".to_string(),
        };
        self.expected(message, help)
    }

    fn unary(&mut self, op: UnaryOp, bp: u8) -> PResult<Expr> {
        let start = self.tok.span;
        self.advance();
        let arg = self.expr_bp(bp)?;
        Ok(Expr {
            span: start.to(arg.span),
            kind: ExprKind::Unary {
                op,
                arg: Box::new(arg),
            },
        })
    }

    /// The current identifier as an [`Ident`], consumed.
    pub(super) fn ident(&mut self) -> Ident {
        let ident = Ident {
            name: self.tok_text().to_string(),
            span: self.tok.span,
        };
        self.advance();
        ident
    }

    /// Primes written directly after the token just consumed.
    pub(super) fn primes(&mut self) -> PResult<(u8, Span)> {
        let mut primes = 0u8;
        let mut end = self.prev.unwrap_or_default();
        while self.at(&Tok::Prime) && self.tok.span.start == end.end {
            let Some(more) = primes.checked_add(1) else {
                self.push(Diagnostic::error(
                    "too many primes",
                    self.tok.span,
                    "at most 255 time derivatives",
                ));
                return Err(Fail);
            };
            primes = more;
            end = self.tok.span;
            self.advance();
        }
        Ok((primes, end))
    }

    /// `q`, `q''`, `f(a, b)` (any spacing before `(`), `x[i]` (no space before `[`).
    fn name_expr(&mut self) -> PResult<Expr> {
        let ident = self.ident();
        let adjacent = self.tok.span.start == ident.span.end;
        if self.at(&Tok::LParen) {
            let open = self.tok.span;
            self.depth += 1;
            self.advance();
            let (args, close) = self.list(Tok::RParen, open)?;
            let mut call = Expr {
                span: ident.span.to(close),
                kind: ExprKind::Call { func: ident, args },
            };
            // `cross(r, v)[3]`, `rot("z", a)[1, 2]`: elements of the call's value.
            while self.at(&Tok::LBracket) && self.tok.span.start == call.span.end {
                let open = self.tok.span;
                self.depth += 1;
                self.advance();
                let (indices, close) = self.list(Tok::RBracket, open)?;
                call = Expr {
                    span: call.span.to(close),
                    kind: ExprKind::Element {
                        base: Box::new(call),
                        indices,
                    },
                };
            }
            return Ok(call);
        }
        if self.at(&Tok::LBracket) && adjacent {
            let open = self.tok.span;
            self.depth += 1;
            self.advance();
            let (indices, close) = self.list(Tok::RBracket, open)?;
            let index = Expr {
                span: ident.span.to(close),
                kind: ExprKind::Index { ident, indices },
            };
            let (primes, last) = self.primes()?;
            if primes == 0 {
                return Ok(index);
            }
            return Ok(Expr {
                span: index.span.to(last),
                kind: ExprKind::Deriv {
                    arg: Box::new(index),
                    primes,
                },
            });
        }
        let (primes, last) = self.primes()?;
        Ok(Expr {
            span: ident.span.to(last),
            kind: ExprKind::Name { ident, primes },
        })
    }

    /// Comma-separated expressions up to `close`; the opening token is consumed.
    pub(super) fn list(&mut self, close: Tok, open: Span) -> PResult<(Vec<Expr>, Span)> {
        let mut items = Vec::new();
        if self.at(&close) {
            let end = self.close(close, open)?;
            return Ok((items, end));
        }
        loop {
            let item = self.expr()?;
            if self.at_word("for") {
                let loops = self.loops()?;
                let span = item.span.to(self.prev.unwrap_or(item.span));
                items.push(Expr {
                    kind: ExprKind::For {
                        body: Box::new(item),
                        loops,
                    },
                    span,
                });
            } else {
                items.push(item);
            }
            if self.at(&Tok::Comma) {
                self.advance();
                continue;
            }
            let end = self.close(close, open)?;
            return Ok((items, end));
        }
    }

    /// `for i in a..b, j in c..d` (the current token is `for`). A comma continues the loops
    /// only when `NAME in` follows it, so that `output x[i] for i in 1..n, y` ends at `y`.
    pub(super) fn loops(&mut self) -> PResult<Vec<IndexRange>> {
        self.advance();
        let mut loops = vec![self.loop_range()?];
        while self.at(&Tok::Comma) && self.comma_then_loop() {
            self.advance();
            loops.push(self.loop_range()?);
        }
        Ok(loops)
    }

    /// At a comma: whether `NAME in` comes next.
    fn comma_then_loop(&self) -> bool {
        let mut look = self.lexer.clone();
        let mut tok = look.next_token();
        while tok.kind == Tok::Newline {
            tok = look.next_token();
        }
        let next = look.next_token();
        tok.kind == Tok::Ident && next.kind == Tok::Ident && &self.src[next.span.range()] == "in"
    }

    /// `i in a..b` after `for`.
    fn loop_range(&mut self) -> PResult<IndexRange> {
        if self.tok.kind != Tok::Ident || is_keyword(self.tok_text()) {
            return self.expected(
                "expected a loop variable after `for`",
                Some("a loop is written `for i in 1..n`"),
            );
        }
        let var = self.ident();
        if !self.at_word("in") {
            return self.expected(
                format!("expected `in` after the loop variable `{}`", var.name),
                Some("a loop is written `for i in 1..n`"),
            );
        }
        self.advance();
        let mut range = self.range()?;
        range.span = var.span.to(range.span);
        range.var = Some(var);
        Ok(range)
    }

    /// `a..b`, both ends expressions.
    pub(super) fn range(&mut self) -> PResult<IndexRange> {
        let start = self.expr()?;
        if !self.at(&Tok::DotDot) {
            return self.expected(
                "expected `..` in a range",
                Some("a range is written `first..last`, as in `1..n`"),
            );
        }
        self.advance();
        let end = self.expr()?;
        Ok(IndexRange {
            var: None,
            span: start.span.to(end.span),
            start,
            end,
        })
    }

    /// Expects the closing `)` or `]` for `open`.
    fn close(&mut self, close: Tok, open: Span) -> PResult<Span> {
        if self.at(&close) {
            let span = self.tok.span;
            self.depth = self.depth.saturating_sub(1);
            self.advance();
            return Ok(span);
        }
        if self.take_lex_error() {
            return Err(Fail);
        }
        let (o, c) = if close == Tok::RParen {
            ("(", ")")
        } else {
            ("[", "]")
        };
        let (span, label) = self.found();
        self.push(
            Diagnostic::error(
                format!("expected `{c}` to close the `{o}` opened here"),
                span,
                label,
            )
            .with_secondary(open, format!("unclosed `{o}`")),
        );
        Err(Fail)
    }

    /// `if COND then A else B`.
    fn if_expr(&mut self) -> PResult<Expr> {
        let if_span = self.tok.span;
        self.advance();
        let cond = self.expr()?;
        if !self.at_word("then") {
            return self.expected_after_if("then", "the condition", if_span);
        }
        self.advance();
        let then = self.expr()?;
        if !self.at_word("else") {
            return self.expected_after_if("else", "`then ...`", if_span);
        }
        self.advance();
        let otherwise = self.expr()?;
        Ok(Expr {
            span: if_span.to(otherwise.span),
            kind: ExprKind::If {
                cond: Box::new(cond),
                then: Box::new(then),
                otherwise: Box::new(otherwise),
            },
        })
    }

    fn expected_after_if<T>(&mut self, word: &str, after: &str, if_span: Span) -> PResult<T> {
        if self.take_lex_error() {
            return Err(Fail);
        }
        let (span, label) = self.found();
        self.push(
            Diagnostic::error(format!("expected `{word}` after {after}"), span, label)
                .with_secondary(if_span, "in this `if`")
                .with_help(
                    "an `if` is written `if COND then A else B`, on one line or inside parentheses",
                ),
        );
        Err(Fail)
    }
}
