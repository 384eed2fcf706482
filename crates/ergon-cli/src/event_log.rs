//! `ergon run --events FILE.csv`: every event that fired, one row each, and the per-event
//! counts of `--stats`.

use std::fmt::Write as _;

use ergon_engine::{Compiled, Run};

use crate::input::Input;

/// The columns of the event log.
const COLUMNS: &str = "t,event,line,action,values";

/// The line (from 1) of a byte offset in `text`.
fn line_of(text: &str, offset: u32) -> usize {
    let end = (offset as usize).min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// A CSV field, quoted when it needs to be.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The log as CSV text: time, the event's condition, the line of its `when`, the action,
/// and for a `set` the values assigned (`y'=-3.2; x=0`).
pub fn event_log_csv(run: &Run, compiled: &Compiled, input: &Input) -> String {
    let mut out = String::from(COLUMNS);
    out.push('\n');
    for r in &run.events {
        let Some(e) = compiled.model.events.get(r.event) else {
            continue;
        };
        let values = r
            .values
            .iter()
            .map(|(name, v)| format!("{name}={v}"))
            .collect::<Vec<_>>()
            .join("; ");
        let _ = writeln!(
            out,
            "{},{},{},{},{}",
            r.t,
            field(&e.what),
            line_of(&input.text, e.span.start),
            r.action,
            field(&values)
        );
    }
    out
}

/// The `--stats` lines of the events: one per event that fired (`event `y < 0` (line 9): 43
/// times`), then how many never fired (a family of limits is often many events).
pub fn count_lines(run: &Run, compiled: &Compiled, input: &Input) -> Vec<String> {
    let mut lines = Vec::new();
    let mut silent = 0;
    for (n, e) in run.event_counts.iter().zip(&compiled.model.events) {
        if *n == 0 {
            silent += 1;
            continue;
        }
        lines.push(format!(
            "event `{}` (line {}): {n} {}",
            e.what,
            line_of(&input.text, e.span.start),
            if *n == 1 { "time" } else { "times" }
        ));
    }
    if silent > 0 {
        let what = if silent == 1 { "event" } else { "events" };
        let all = if silent == run.event_counts.len() && silent > 1 {
            "all "
        } else {
            ""
        };
        lines.push(format!("{all}{silent} {what} never fired"));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_with_commas_and_quotes_are_quoted() {
        assert_eq!(field("y < 0"), "y < 0");
        assert_eq!(field("min(a, b) > 0"), "\"min(a, b) > 0\"");
        assert_eq!(field("a\"b"), "\"a\"\"b\"");
    }

    #[test]
    fn lines_count_from_one() {
        let text = "a\nb\nwhen y < 0: set y' = 0\n";
        assert_eq!(line_of(text, 0), 1);
        assert_eq!(line_of(text, 4), 3);
        assert_eq!(line_of(text, 1000), 4);
    }
}
