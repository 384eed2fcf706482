//! Diagnostics as plain data: what went wrong, where, and how to fix it.

use crate::span::Span;

/// How serious a [`Diagnostic`] is.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Severity {
    /// The model cannot be used.
    Error,
    /// The model is usable but probably not what was meant.
    Warning,
    /// Extra information attached to the run.
    Note,
}

/// A message attached to a span of the source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    /// The text the label points at.
    pub span: Span,
    /// What to say about it (may be empty).
    pub message: String,
}

/// One problem found in a model file, rendered by [`crate::render`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct Diagnostic {
    /// Error, warning or note.
    pub severity: Severity,
    /// The headline, in the user's words (`expected an expression after `*``).
    pub message: String,
    /// The span the problem is at, with a caret and label under it.
    pub primary: Label,
    /// Related places (for example the `(` an unclosed group started at).
    pub secondary: Vec<Label>,
    /// A suggestion printed as `= help: ...`.
    pub help: Option<String>,
    /// How many more diagnostics like this one were folded into it (see
    /// [`Diagnostic::repeat_key`]): a mistake inside a loop over a million values is
    /// reported once, "and 999,999 more like it".
    pub repeats: u64,
}

impl Diagnostic {
    fn new(
        severity: Severity,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity,
            message: message.into(),
            primary: Label {
                span,
                message: label.into(),
            },
            secondary: Vec::new(),
            help: None,
            repeats: 0,
        }
    }

    /// What the repeats of one mistake share: the severity, the place, and the message up
    /// to the numbers in it (`index 7 is out of range` repeats `index 6 is out of range`).
    pub fn repeat_key(&self) -> RepeatKey {
        let mut message = String::with_capacity(self.message.len());
        let mut in_number = false;
        for c in self.message.chars() {
            if c.is_ascii_digit() {
                if !in_number {
                    message.push('#');
                }
                in_number = true;
            } else {
                in_number = false;
                message.push(c);
            }
        }
        RepeatKey {
            severity: self.severity,
            span: self.primary.span,
            message,
        }
    }

    /// An error at `span` with the headline `message` and the caret label `label`.
    pub fn error(message: impl Into<String>, span: Span, label: impl Into<String>) -> Self {
        Self::new(Severity::Error, message, span, label)
    }

    /// A warning at `span`.
    pub fn warning(message: impl Into<String>, span: Span, label: impl Into<String>) -> Self {
        Self::new(Severity::Warning, message, span, label)
    }

    /// A note at `span`.
    pub fn note(message: impl Into<String>, span: Span, label: impl Into<String>) -> Self {
        Self::new(Severity::Note, message, span, label)
    }

    /// Adds (or replaces) the `= help:` line.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Adds a secondary label pointing at a related place.
    pub fn with_secondary(mut self, span: Span, label: impl Into<String>) -> Self {
        self.secondary.push(Label {
            span,
            message: label.into(),
        });
        self
    }

    /// True for [`Severity::Error`].
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// See [`Diagnostic::repeat_key`].
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct RepeatKey {
    severity: Severity,
    span: Span,
    message: String,
}

/// A list of diagnostics that folds repeats as they come: a repeat of a diagnostic already
/// in the list adds one to that one's [`Diagnostic::repeats`] instead of a new entry, so
/// neither the list nor what is printed of it grows with the number of times a loop
/// makes the same mistake.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    list: Vec<Diagnostic>,
    index: std::collections::HashMap<RepeatKey, usize>,
}

impl Diagnostics {
    /// An empty list.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `d`, or counts it as a repeat. Returns the index of the new entry, or `None`
    /// for a repeat.
    pub fn push(&mut self, d: Diagnostic) -> Option<usize> {
        let key = d.repeat_key();
        if let Some(&i) = self.index.get(&key) {
            self.list[i].repeats += 1 + d.repeats;
            return None;
        }
        self.index.insert(key, self.list.len());
        self.list.push(d);
        Some(self.list.len() - 1)
    }

    /// The diagnostics, repeats folded, in the order of their first occurrence.
    pub fn as_slice(&self) -> &[Diagnostic] {
        &self.list
    }

    /// The entry at `i` (as returned by [`Diagnostics::push`]).
    pub fn get_mut(&mut self, i: usize) -> Option<&mut Diagnostic> {
        self.list.get_mut(i)
    }

    /// Whether any entry is an error.
    pub fn has_error(&self) -> bool {
        self.list.iter().any(Diagnostic::is_error)
    }

    /// The list.
    pub fn into_vec(self) -> Vec<Diagnostic> {
        self.list
    }
}

/// `diags` with repeats folded into their first occurrence (see [`Diagnostics`]).
pub fn group_repeated(diags: impl IntoIterator<Item = Diagnostic>) -> Vec<Diagnostic> {
    let mut out = Diagnostics::new();
    for d in diags {
        out.push(d);
    }
    out.into_vec()
}

/// The candidate closest to `name` by edit distance, for "did you mean" hints.
///
/// A candidate equal to `name` up to letter case always wins. Otherwise the
/// distance (insertions, deletions, substitutions, adjacent swaps) may be at most a third
/// of the longer name, and must be smaller than the shorter one, so one-letter names
/// (`x` vs `T`) are never "corrected" into each other. Ties go to the earliest candidate.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let name_len = name.chars().count();
    let mut best: Option<(usize, &'a str)> = None;
    for cand in candidates {
        if cand == name {
            continue;
        }
        if cand.to_lowercase() == name.to_lowercase() {
            return Some(cand);
        }
        let cand_len = cand.chars().count();
        let limit = (name_len.max(cand_len) / 3).max(1);
        let d = edit_distance(name, cand);
        if d <= limit && d < name_len.min(cand_len) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, cand));
        }
    }
    best.map(|(_, c)| c)
}

/// Optimal-string-alignment distance: Levenshtein plus swaps of adjacent characters,
/// because `parma` for `param` is the most common typo of all.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for (j, cell) in d.iter_mut().enumerate().take(w) {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1)
                .min(d[i * w + j - 1] + 1)
                .min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("abc", ""), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("parma", "param"), 1);
        assert_eq!(edit_distance("θx", "θy"), 1);
    }

    #[test]
    fn suggestions() {
        let kws = ["title", "param", "coord", "let", "sim", "output"];
        assert_eq!(suggest("parm", kws), Some("param"));
        assert_eq!(suggest("parma", kws), Some("param"));
        assert_eq!(suggest("tittle", kws), Some("title"));
        assert_eq!(suggest("Param", kws), Some("param"));
        assert_eq!(suggest("outptu", kws), Some("output"));
        assert_eq!(suggest("banana", kws), None);
        assert_eq!(suggest("x", ["T", "V"]), None);
        assert_eq!(suggest("v", ["T", "V"]), Some("V"));
        assert_eq!(suggest("param", kws), None);
    }

    #[test]
    fn builder() {
        let d = Diagnostic::error("bad", Span::new(1, 2), "here")
            .with_secondary(Span::new(0, 1), "there")
            .with_help("fix it");
        assert!(d.is_error());
        assert_eq!(d.to_string(), "bad");
        assert_eq!(d.secondary.len(), 1);
        assert_eq!(d.help.as_deref(), Some("fix it"));
    }
}
