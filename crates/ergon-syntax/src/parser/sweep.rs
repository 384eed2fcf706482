//! `sweep k = 1, 2, 4` and `sweep response = x, input = u, omega = w`: the cases and the
//! frequency-response request that `ergon sweep` takes from the model when no flags say
//! otherwise. `response` after `sweep` starts the second form, so a parameter of that name
//! cannot be swept from the model (it still can with `--param`).

use super::{PResult, Parser};
use crate::ast::{Setting, StmtKind, SweepStmt};
use crate::lexer::Tok;

const SWEEP_FORMS: &str = "write `sweep k = 1, 2, 4`, `sweep w = logspace(1, 100, 9)` or \
`sweep response = x, input = F0*sin(w*t), omega = w`";

impl Parser<'_> {
    /// The statement after the keyword `sweep`.
    pub(super) fn sweep_stmt(&mut self) -> PResult<StmtKind> {
        self.advance();
        if self.at_word("response") && self.peek_kind() == Tok::Assign {
            let mut settings = Vec::new();
            loop {
                // `input` is a keyword elsewhere; here it is a setting's name.
                if self.tok.kind != Tok::Ident {
                    return self.expected(
                        "expected a sweep setting such as `input` or `omega`",
                        Some(SWEEP_FORMS),
                    );
                }
                let key = self.ident();
                self.assign(key.span)?;
                let value = self.expr()?;
                settings.push(Setting { key, value });
                if !self.at(&Tok::Comma) {
                    break;
                }
                self.advance();
            }
            return Ok(StmtKind::Sweep(SweepStmt::Response(settings)));
        }
        if self.tok.kind != Tok::Ident {
            return self.expected("expected the swept name after `sweep`", Some(SWEEP_FORMS));
        }
        let name = self.defined_name("the swept name")?;
        if !self.at(&Tok::Assign) {
            return self.expected(
                format!("expected `=` and the values after `sweep {}`", name.name),
                Some(SWEEP_FORMS),
            );
        }
        self.advance();
        let mut values = vec![self.expr()?];
        while self.at(&Tok::Comma) {
            self.advance();
            values.push(self.expr()?);
        }
        Ok(StmtKind::Sweep(SweepStmt::Values { name, values }))
    }
}
