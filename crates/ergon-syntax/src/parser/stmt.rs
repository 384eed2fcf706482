//! Statements: one per line, recognized by their first word.

use super::{is_keyword, Fail, PResult, Parser, RESERVED, STMT_KEYWORDS};
use crate::ast::{
    CoordItem, EnergyKind, ExprKind, Ident, OutputItem, ParamItem, Setting, Stmt, StmtKind,
};
use crate::diagnostic::{suggest, Diagnostic};
use crate::lexer::{Tok, Token};
use crate::span::Span;

const STATEMENT_FORMS: &str = "statements look like `param m = 1`, `coord q = 0, q' = 0`, \
`let x = ...`, `T = ...`, `V = ...`, `D = ...`, `F(q) = ...`, `sim stop = 10` or `output q`";

impl Parser<'_> {
    pub(super) fn statement(&mut self) -> PResult<Stmt> {
        let head = self.tok.span;
        if self.take_lex_error() {
            return Err(Fail);
        }
        let (kind, head_span) = match &self.tok.kind {
            Tok::Ident => {
                let word = self.tok_text();
                match word {
                    "title" => (self.title()?, head),
                    "param" => (self.keyword_items(Self::param_item)?, head),
                    "coord" => (self.keyword_items(Self::coord_item)?, head),
                    "sim" => (self.keyword_items(Self::setting)?, head),
                    "output" => (self.keyword_items(Self::output_item)?, head),
                    "let" => (self.let_stmt()?, head),
                    "F" if self.peek_kind() == Tok::LParen => self.force()?,
                    _ if RESERVED.contains(&word) => return self.reserved(word),
                    _ => match EnergyKind::from_letter(word) {
                        Some(kind) => (self.energy(kind)?, head),
                        None => return self.unknown_statement(),
                    },
                }
            }
            Tok::RParen | Tok::RBracket => return self.unbalanced(),
            _ => return self.unknown_statement(),
        };
        let span = head.to(self.prev.unwrap_or(head));
        self.end_of_statement()?;
        Ok(Stmt {
            kind,
            span,
            head_span,
        })
    }

    /// The statement must end here: a newline or the end of the file.
    pub(super) fn end_of_statement(&mut self) -> PResult<()> {
        if self.at_line_end() {
            return Ok(());
        }
        if matches!(self.tok.kind, Tok::RParen | Tok::RBracket) {
            return self.unbalanced();
        }
        let help = match self.tok.kind {
            Tok::Ident | Tok::Number | Tok::LParen => {
                Some("to multiply, write `*`; to start another statement, use a new line")
            }
            _ => None,
        };
        self.expected("expected the end of the statement", help)
    }

    fn unbalanced<T>(&mut self) -> PResult<T> {
        let (what, open) = if self.at(&Tok::RParen) {
            ("parenthesis", "(")
        } else {
            ("bracket", "[")
        };
        let label = format!("this `{}` has no matching `{open}`", self.tok_text());
        self.push(Diagnostic::error(
            format!("unbalanced {what}"),
            self.tok.span,
            label,
        ));
        self.advance();
        Err(Fail)
    }

    fn reserved<T>(&mut self, word: &str) -> PResult<T> {
        self.push(
            Diagnostic::error(
                format!("`{word}` statements are not supported yet"),
                self.tok.span,
                "planned for a later version",
            )
            .with_help("see \"Planned extensions\" in the language guide"),
        );
        self.advance();
        Err(Fail)
    }

    fn unknown_statement<T>(&mut self) -> PResult<T> {
        let span = self.tok.span;
        let mut help = STATEMENT_FORMS.to_string();
        let mut label = "a statement starts with a keyword, an energy name or `F(q)`".to_string();
        if self.tok.kind == Tok::Ident {
            let word = self.tok_text();
            let candidates = STMT_KEYWORDS.iter().chain(&["T", "V", "D", "L", "P"]);
            if let Some(fix) = suggest(word, candidates.copied()) {
                help = format!("did you mean `{fix}`?");
            } else if !is_keyword(word) && self.peek_kind() == Tok::Assign {
                label = format!("`{word}` is not a statement keyword");
                help = format!("to define `{word}`, write `let {word} = ...`");
            }
        }
        self.push(Diagnostic::error("unknown statement", span, label).with_help(help));
        self.advance();
        Err(Fail)
    }

    fn title(&mut self) -> PResult<StmtKind> {
        self.advance();
        let Tok::Str(text) = &self.tok.kind else {
            return self.expected(
                "expected a quoted title after `title`",
                Some("write the title in double quotes: `title \"Pendulum\"`"),
            );
        };
        let text = text.clone();
        self.advance();
        Ok(StmtKind::Title(text))
    }

    /// `KEYWORD item, item, ...` for `param`, `coord`, `sim` and `output`.
    fn keyword_items<I>(&mut self, item: fn(&mut Self) -> PResult<I>) -> PResult<StmtKind>
    where
        Vec<I>: IntoStmt,
    {
        self.advance();
        let mut items = vec![item(self)?];
        while self.at(&Tok::Comma) {
            self.advance();
            items.push(item(self)?);
        }
        Ok(items.into_stmt())
    }

    /// A name that is being defined; `what` is used in the message when it is missing.
    fn defined_name(&mut self, what: &str) -> PResult<Ident> {
        let after = self
            .prev
            .map_or(String::new(), |p| self.text(p).to_string());
        if self.tok.kind == Tok::Ident && !is_keyword(self.tok_text()) {
            return Ok(self.ident());
        }
        let help = (self.tok.kind == Tok::Ident)
            .then(|| format!("`{}` is a keyword and cannot be a name", self.tok_text()));
        self.expected(format!("expected {what} after `{after}`"), help.as_deref())
    }

    fn no_index(&mut self, name: &Ident) -> PResult<()> {
        if self.at(&Tok::LBracket) && self.tok.span.start == name.span.end {
            self.push(
                Diagnostic::error(
                    "indexed families are not supported yet",
                    self.tok.span,
                    "planned for a later version",
                )
                .with_help(format!(
                    "define each member separately: `{0}1`, `{0}2`, ...",
                    name.name
                )),
            );
            return Err(Fail);
        }
        Ok(())
    }

    /// `=` after the left-hand side written as `lhs`.
    fn assign(&mut self, lhs: Span) -> PResult<()> {
        self.assign_or(lhs, None)
    }

    /// `=` after `lhs`, with `help` when it is missing (unless `==` was written).
    fn assign_or(&mut self, lhs: Span, help: Option<String>) -> PResult<()> {
        if self.at(&Tok::Assign) {
            self.advance();
            return Ok(());
        }
        let lhs = self.text(lhs).to_string();
        let help = if self.tok.kind == Tok::EqEq {
            Some("`==` compares; a definition uses `=`".to_string())
        } else {
            help
        };
        self.expected(format!("expected `=` after `{lhs}`"), help.as_deref())
    }

    fn param_item(&mut self) -> PResult<ParamItem> {
        let name = self.defined_name("a parameter name")?;
        self.no_index(&name)?;
        self.assign(name.span)?;
        let value = self.expr()?;
        let unit = if self.at(&Tok::LBracket) {
            let open = self.tok.span;
            match self.lexer.unit(open) {
                Ok((text, span)) => {
                    // The unit was read straight from the source: stand in a `]` token
                    // for it, which does not continue the line, and resume after it.
                    self.tok = Token {
                        kind: Tok::RBracket,
                        span,
                    };
                    self.advance();
                    Some((text, span))
                }
                Err(diag) => {
                    self.push(diag);
                    self.advance();
                    return Err(Fail);
                }
            }
        } else {
            None
        };
        Ok(ParamItem { name, value, unit })
    }

    fn coord_item(&mut self) -> PResult<CoordItem> {
        let name = self.defined_name("a coordinate name")?;
        self.no_index(&name)?;
        let (primes, last) = self.primes()?;
        let help = format!(
            "give an initial value: `coord {0} = 0` (position) or `coord {0}' = 0` (velocity)",
            name.name
        );
        // `coord x` alone declares a coordinate starting at 0 (the elaborator warns).
        if primes == 0 && matches!(self.tok.kind, Tok::Comma | Tok::Newline | Tok::Eof) {
            return Ok(CoordItem {
                name,
                primes,
                value: None,
            });
        }
        self.assign_or(name.span.to(last), Some(help))?;
        let value = Some(self.expr()?);
        Ok(CoordItem {
            name,
            primes,
            value,
        })
    }

    fn setting(&mut self) -> PResult<Setting> {
        let key = self.defined_name("a setting name")?;
        self.assign(key.span)?;
        let value = self.expr()?;
        Ok(Setting { key, value })
    }

    fn output_item(&mut self) -> PResult<OutputItem> {
        if self.tok.kind == Tok::Ident
            && !is_keyword(self.tok_text())
            && self.peek_kind() == Tok::Assign
        {
            let name = self.ident();
            self.advance();
            let expr = self.expr()?;
            return Ok(OutputItem {
                name: name.name,
                name_span: name.span,
                expr,
            });
        }
        let expr = self.expr()?;
        match expr.kind {
            ExprKind::Name { .. } | ExprKind::Index { .. } => Ok(OutputItem {
                name: self.text(expr.span).to_string(),
                name_span: expr.span,
                expr,
            }),
            _ => {
                let text = self.text(expr.span);
                self.push(
                    Diagnostic::error(
                        "an output item is a name or `NAME = EXPR`",
                        expr.span,
                        "an expression without a name",
                    )
                    .with_help(format!("give the column a name: `output y = {text}`")),
                );
                Err(Fail)
            }
        }
    }

    fn let_stmt(&mut self) -> PResult<StmtKind> {
        self.advance();
        let name = self.defined_name("a name")?;
        self.no_index(&name)?;
        if self.at(&Tok::Prime) && self.tok.span.start == name.span.end {
            self.push(
                Diagnostic::error(
                    "a `let` cannot define a derivative",
                    self.tok.span,
                    "remove this `'`",
                )
                .with_help(format!(
                    "`{0}'` is computed from `let {0} = ...`; define `{0}` instead",
                    name.name
                )),
            );
            return Err(Fail);
        }
        self.assign(name.span)?;
        let value = self.expr()?;
        Ok(StmtKind::Let { name, value })
    }

    fn energy(&mut self, kind: EnergyKind) -> PResult<StmtKind> {
        let head = self.tok.span;
        self.advance();
        self.assign(head)?;
        let value = self.expr()?;
        Ok(StmtKind::Energy { kind, value })
    }

    /// `F(q) = EXPR`; the head span is the whole `F(q)`.
    fn force(&mut self) -> PResult<(StmtKind, Span)> {
        let f = self.tok.span;
        self.advance();
        let open = self.tok.span;
        self.depth += 1;
        self.advance();
        if self.tok.kind != Tok::Ident || is_keyword(self.tok_text()) {
            return self.expected(
                "expected a coordinate name in `F(...)`",
                Some("a generalized force is written `F(q) = ...` for a coordinate `q`"),
            );
        }
        let coord = self.ident();
        if self.at(&Tok::Prime) {
            self.push(
                Diagnostic::error(
                    "a generalized force acts on a coordinate, not on its derivative",
                    self.tok.span,
                    "remove this `'`",
                )
                .with_help(format!(
                    "write `F({}) = ...`; the right-hand side may use velocities",
                    coord.name
                )),
            );
            return Err(Fail);
        }
        if !self.at(&Tok::RParen) {
            let (span, label) = self.found();
            self.push(
                Diagnostic::error("expected `)` to close the `(` opened here", span, label)
                    .with_secondary(open, "unclosed `(`")
                    .with_help("a generalized force is written `F(q) = ...` for a coordinate `q`"),
            );
            return Err(Fail);
        }
        self.depth -= 1;
        let close = self.tok.span;
        self.advance();
        let head = f.to(close);
        self.assign(head)?;
        let value = self.expr()?;
        Ok((StmtKind::Force { coord, value }, head))
    }
}

/// Wraps the items of a keyword statement into its [`StmtKind`].
trait IntoStmt {
    fn into_stmt(self) -> StmtKind;
}

impl IntoStmt for Vec<ParamItem> {
    fn into_stmt(self) -> StmtKind {
        StmtKind::Param(self)
    }
}

impl IntoStmt for Vec<CoordItem> {
    fn into_stmt(self) -> StmtKind {
        StmtKind::Coord(self)
    }
}

impl IntoStmt for Vec<Setting> {
    fn into_stmt(self) -> StmtKind {
        StmtKind::Sim(self)
    }
}

impl IntoStmt for Vec<OutputItem> {
    fn into_stmt(self) -> StmtKind {
        StmtKind::Output(self)
    }
}
