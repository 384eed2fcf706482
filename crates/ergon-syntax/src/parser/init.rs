//! `init steady x, p1` and `init solve a, b : EQ1 = EQ2, ...`: the unknowns and equations of
//! an initialization. `steady` and `solve` are words of this statement only, not keywords.

use super::{Fail, PResult, Parser};
use crate::ast::{BinOp, ExprKind, InitEquation, InitMode, InitStmt, InitUnknown, StmtKind};
use crate::diagnostic::Diagnostic;
use crate::lexer::Tok;

const INIT_FORMS: &str =
    "write `init steady x, p1` (the system at rest), `init solve a, b : EQ1 = EQ2, EQ3 = EQ4` or `init keep theta` (values the constraints must not change)";

impl Parser<'_> {
    /// The statement after the keyword `init`.
    pub(super) fn init_stmt(&mut self) -> PResult<StmtKind> {
        self.advance();
        let mode = if self.at_word("steady") {
            InitMode::Steady
        } else if self.at_word("solve") {
            InitMode::Solve
        } else if self.at_word("keep") {
            InitMode::Keep
        } else {
            return self.expected(
                "expected `steady`, `solve` or `keep` after `init`",
                Some(INIT_FORMS),
            );
        };
        let mode_span = self.tok.span;
        self.advance();
        let mut unknowns = vec![self.init_unknown()?];
        while self.at(&Tok::Comma) {
            self.advance();
            unknowns.push(self.init_unknown()?);
        }
        let mut equations = Vec::new();
        match mode {
            InitMode::Steady | InitMode::Keep => {
                if self.at(&Tok::Colon) {
                    self.push(
                        Diagnostic::error(
                            format!("`init {}` takes no equations", self.text(mode_span)),
                            self.tok.span,
                            "equations start here",
                        )
                        .with_help("`steady` sets every listed unknown's rate to zero; to write equations, use `init solve a, b : EQ1 = EQ2`"),
                    );
                    return Err(Fail);
                }
            }
            InitMode::Solve => {
                if !self.at(&Tok::Colon) {
                    return self.expected(
                        "expected `:` and the equations after the unknowns of `init solve`",
                        Some("write `init solve a, b : EQ1 = EQ2, EQ3 = EQ4`"),
                    );
                }
                self.advance();
                equations.push(self.init_equation()?);
                while self.at(&Tok::Comma) {
                    self.advance();
                    equations.push(self.init_equation()?);
                }
            }
        }
        Ok(StmtKind::Init(InitStmt {
            mode,
            mode_span,
            unknowns,
            equations,
        }))
    }

    /// `x`, `x'`, `p[2]`, `p[i] for i in 1..n`.
    fn init_unknown(&mut self) -> PResult<InitUnknown> {
        let expr = self.expr()?;
        if !matches!(
            expr.kind,
            ExprKind::Name { .. } | ExprKind::Index { .. } | ExprKind::Deriv { .. }
        ) {
            self.push(
                Diagnostic::error(
                    "an unknown of `init` is a name or an element",
                    expr.span,
                    "not a name",
                )
                .with_help("list the coordinates, velocities, states or parameters whose initial values are solved for, as in `init steady x, p[2]`"),
            );
            return Err(Fail);
        }
        let loops = if self.at_word("for") {
            self.loops()?
        } else {
            Vec::new()
        };
        Ok(InitUnknown { expr, loops })
    }

    /// `LHS = RHS`, with trailing loops.
    fn init_equation(&mut self) -> PResult<InitEquation> {
        let lhs = self.expr()?;
        if !self.at(&Tok::Assign) {
            if let ExprKind::Binary { op: BinOp::Eq, .. } = lhs.kind {
                self.push(
                    Diagnostic::error(
                        "an equation of `init solve` is written with `=`, not `==`",
                        lhs.span,
                        "a comparison",
                    )
                    .with_help("`==` compares; write the equation as `x^3 + x = 10`"),
                );
                return Err(Fail);
            }
            return self.expected(
                "expected `=` in the equation",
                Some("each equation of `init solve` is written `LHS = RHS`"),
            );
        }
        self.advance();
        let rhs = self.expr()?;
        let loops = if self.at_word("for") {
            self.loops()?
        } else {
            Vec::new()
        };
        let span = lhs.span.to(self.prev.unwrap_or(rhs.span));
        Ok(InitEquation {
            lhs,
            rhs,
            loops,
            span,
        })
    }
}
