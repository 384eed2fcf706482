//! `plot x, y; P1, P2`: which outputs share a panel of the `--plot` figure. `plot` is a
//! statement word only at the start of a line, so it stays free as a name.

use super::{PResult, Parser};
use crate::ast::{PlotItem, StmtKind};
use crate::lexer::Tok;

impl Parser<'_> {
    /// The items of a `plot` statement, panels separated by `;`.
    pub(super) fn plot_stmt(&mut self) -> PResult<StmtKind> {
        self.advance();
        let mut panels = vec![Vec::new()];
        loop {
            let item = self.expr()?;
            let name: String = self
                .text(item.span)
                .chars()
                .filter(|c| !c.is_whitespace())
                .collect();
            if let Some(panel) = panels.last_mut() {
                panel.push(PlotItem {
                    name,
                    span: item.span,
                });
            }
            if self.at(&Tok::Comma) {
                self.advance();
            } else if self.at_semicolon() {
                // `;` is an error token everywhere else (one statement per line).
                self.advance();
                panels.push(Vec::new());
            } else {
                break;
            }
        }
        Ok(StmtKind::Plot(panels))
    }

    fn at_semicolon(&self) -> bool {
        matches!(self.tok.kind, Tok::Error(_)) && self.tok_text() == ";"
    }
}

#[cfg(test)]
mod tests {
    use crate::ast::StmtKind;
    use crate::parse;

    #[test]
    fn panels_are_separated_by_semicolons() {
        let (m, diags) = parse("plot x, th[2]'; P1 , P2\nlet plot = 2\n");
        assert!(diags.is_empty(), "{diags:?}");
        let StmtKind::Plot(panels) = &m.stmts[0].kind else {
            panic!("{:?}", m.stmts[0].kind);
        };
        let names: Vec<Vec<&str>> = panels
            .iter()
            .map(|p| p.iter().map(|i| i.name.as_str()).collect())
            .collect();
        assert_eq!(names, vec![vec!["x", "th[2]'"], vec!["P1", "P2"]]);
        assert_eq!(m.stmts.len(), 2, "`plot` stays a name");
    }

    #[test]
    fn a_semicolon_elsewhere_is_still_an_error() {
        let (_, diags) = parse("let a = 1; let b = 2\n");
        assert!(
            diags[0].message.contains("unexpected character `;`"),
            "{diags:?}"
        );
    }
}
