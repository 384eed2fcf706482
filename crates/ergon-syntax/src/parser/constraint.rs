//! `constraint NAME: LHS = RHS`: a holonomic constraint of a closed kinematic chain.

use super::{Fail, PResult, Parser};
use crate::ast::{BinOp, ConstraintStmt, ExprKind, FamilyHead, StmtKind};
use crate::diagnostic::Diagnostic;
use crate::lexer::Tok;

const CONSTRAINT_FORM: &str =
    "a constraint is written `constraint rod: x^2 + y^2 = l^2` (the name may be left out: `constraint: ...`)";

impl Parser<'_> {
    /// `constraint [NAME | NAME[i in 1..n]] : LHS = RHS`.
    pub(super) fn constraint_stmt(&mut self) -> PResult<StmtKind> {
        self.advance();
        let head = if self.at(&Tok::Colon) {
            None
        } else {
            let name = self.defined_name("a constraint name")?;
            Some(match self.family_ranges(&name)? {
                Some(head) => {
                    if let Some(r) = head.ranges.iter().find(|r| r.var.is_none()) {
                        self.push(
                            Diagnostic::error(
                                "a family of constraints needs an index variable for every range",
                                r.span,
                                "no variable names this index",
                            )
                            .with_help(format!(
                                "name it, so that the equation can use it: `constraint {}[i in {}..{}]: ...`",
                                head.name.name, r.start, r.end
                            )),
                        );
                        return Err(Fail);
                    }
                    head
                }
                None => FamilyHead {
                    span: name.span,
                    name,
                    ranges: Vec::new(),
                },
            })
        };
        if !self.at(&Tok::Colon) {
            let after = if head.is_some() {
                "the constraint's name"
            } else {
                "`constraint`"
            };
            return self.expected(format!("expected `:` after {after}"), Some(CONSTRAINT_FORM));
        }
        self.advance();
        let lhs = self.expr()?;
        if !self.at(&Tok::Assign) {
            if let ExprKind::Binary { op: BinOp::Eq, .. } = lhs.kind {
                self.push(
                    Diagnostic::error(
                        "a constraint is written with `=`, not `==`",
                        lhs.span,
                        "a comparison",
                    )
                    .with_help(CONSTRAINT_FORM),
                );
                return Err(Fail);
            }
            return self.expected("expected `=` in the constraint", Some(CONSTRAINT_FORM));
        }
        self.advance();
        let rhs = self.expr()?;
        Ok(StmtKind::Constraint(Box::new(ConstraintStmt {
            head,
            lhs,
            rhs,
        })))
    }
}
