//! The `plot` statement: each item names output columns (a family's name stands for all of
//! its columns), checked against the output list so that a typo is found at its place.

use ergon_syntax::{suggest, Module, StmtKind};

use super::Elaborator;
use crate::Output;

impl Elaborator<'_> {
    /// The panels of the model's `plot` statement (at most one), as column names.
    pub(super) fn plot_groups(&mut self, module: &Module, outputs: &[Output]) -> Vec<Vec<String>> {
        let mut groups = Vec::new();
        let mut first = None;
        for stmt in &module.stmts {
            let StmtKind::Plot(panels) = &stmt.kind else {
                continue;
            };
            if let Some(first) = first {
                self.error(stmt.head_span, "a second `plot` statement", "second")
                    .secondary
                    .push(ergon_syntax::Label {
                        span: first,
                        message: "first here; separate panels with `;` in one statement".into(),
                    });
                continue;
            }
            first = Some(stmt.head_span);
            for panel in panels {
                let mut columns = Vec::new();
                for item in panel {
                    let family = format!("{}[", item.name);
                    let found: Vec<String> = outputs
                        .iter()
                        .filter(|o| o.name == item.name || o.name.starts_with(&family))
                        .map(|o| o.name.clone())
                        .collect();
                    if found.is_empty() {
                        let names = outputs.iter().map(|o| o.name.as_str());
                        let hint = suggest(&item.name, names.clone())
                            .map(|s| format!("did you mean `{s}`? "))
                            .unwrap_or_default();
                        let list = names.collect::<Vec<_>>().join(", ");
                        self.error(
                            item.span,
                            format!("`plot`: no output column `{}`", item.name),
                            "not an output",
                        )
                        .help = Some(format!("{hint}the outputs are {list}"));
                    }
                    columns.extend(found);
                }
                groups.push(columns);
            }
        }
        groups
    }
}
