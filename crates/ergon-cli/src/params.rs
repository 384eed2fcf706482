//! `--params FILE`: a readable parameter file (`NAME = VALUE`, arrays, `sim stop = 2`), read
//! by `ergon-cards`; and the helpers shared with `--cards` that render a problem at a line
//! and columns of a text file and set a model's `sim` times.

use std::io::IsTerminal;
use std::path::Path;

use ergon_cards::ParamFile;
use ergon_engine::{Backend, Compiled};
use ergon_model::{Model, Setting};
use ergon_syntax::{Diagnostic, Span};

use crate::input::{self, Input};
use crate::{report_error, Exit};

/// Read a text file, or report why not.
pub fn read_text(path: &Path) -> Result<String, Exit> {
    std::fs::read_to_string(path).map_err(|e| {
        report_error(&format!("cannot read `{}`: {e}", path.display()));
        Exit(1)
    })
}

/// Byte offset of 1-based `column` (in characters) of 1-based `line` in `text`.
fn offset(text: &str, line: usize, column: usize) -> usize {
    let mut start = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let body = l.trim_end_matches(['\n', '\r']);
            let extra = column.saturating_sub(1);
            let bytes = body
                .char_indices()
                .nth(extra)
                .map(|(b, _)| b)
                .unwrap_or(body.len() + extra.saturating_sub(body.chars().count()));
            return start + bytes.min(body.len());
        }
        start += l.len();
    }
    text.len()
}

/// Render an error at `line`, columns `first..=last` (the whole line when `None`) of `text`,
/// in the style of the model's diagnostics.
pub fn render_at(
    path: &Path,
    text: &str,
    line: usize,
    columns: Option<(usize, usize)>,
    message: &str,
    label: &str,
    help: Option<String>,
) {
    let line_len = text
        .lines()
        .nth(line.saturating_sub(1))
        .map(|l| l.chars().count())
        .unwrap_or(0);
    let (a, b) = columns.unwrap_or((1, line_len.max(1)));
    let start = offset(text, line, a);
    let end = offset(text, line, b + 1).max(start);
    let span = Span {
        start: start as u32,
        end: end as u32,
    };
    let mut d = Diagnostic::error(message, span, label);
    d.help = help;
    let color = std::io::stderr().is_terminal();
    eprint!(
        "{}",
        ergon_syntax::render(&[d], text, &path.display().to_string(), color)
    );
}

/// Read and parse `--params FILE`, if given; errors are rendered (exit 1).
pub fn load(path: Option<&Path>) -> Result<Option<ParamFile>, Exit> {
    let Some(path) = path else {
        return Ok(None);
    };
    let text = read_text(path)?;
    ergon_cards::parse_params(&text).map(Some).map_err(|e| {
        render_at(
            path,
            &text,
            e.line,
            Some((e.column, e.column + e.length - 1)),
            &e.why,
            "here",
            None,
        );
        Exit(1)
    })
}

/// Replace a `sim` setting of the model by a number (`start`, `stop`, `print`).
pub fn set_sim(model: &mut Model, name: &str, value: f64) -> Result<(), String> {
    let expr = model
        .parse_expr(&format!("{value:?}"))
        .map_err(|_| format!("{value} cannot be a `{name}` setting"))?;
    let setting = Some(Setting {
        value: expr,
        span: Span::default(),
    });
    match name {
        "start" => model.sim.start = setting,
        "stop" => model.sim.stop = setting,
        "print" => model.sim.print = setting,
        _ => return Err(format!("`{name}` is not a sim setting")),
    }
    Ok(())
}

/// Load and compile the model of `ergon run`, with the parameter file's `sim` settings.
pub fn compile(
    path: &Path,
    backend: Backend,
    overrides: &[(String, f64)],
    params: Option<&ParamFile>,
) -> Result<(Input, Compiled), Exit> {
    let (input, loaded) = input::load(path, overrides)?;
    let mut model = loaded.model;
    for (name, value) in params.map(|p| p.sim.as_slice()).unwrap_or_default() {
        set_sim(&mut model, name, *value).map_err(|e| {
            report_error(&e);
            Exit(1)
        })?;
    }
    let compiled = ergon_engine::compile(model, backend).map_err(|e| input.engine_error(&e))?;
    Ok((input, compiled))
}
