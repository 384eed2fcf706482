//! Rendering diagnostics to text in the rustc style, via annotate-snippets.

use annotate_snippets::{AnnotationKind, Group, Level, Renderer, Snippet};

use crate::diagnostic::{Diagnostic, Severity};
use crate::span::{floor_boundary, Span};

/// Renders `diagnostics` against `source` as rustc-style text.
///
/// Each diagnostic is a headline (`error: ...`), a `--> path:line:col` pointer, the
/// source lines with carets and labels, and an optional `= help:` line; diagnostics are
/// separated by a blank line. `color` selects ANSI styling. Spans that fall outside the
/// source or inside a character are clamped, so rendering never panics.
pub fn render(diagnostics: &[Diagnostic], source: &str, path: &str, color: bool) -> String {
    let renderer = if color {
        Renderer::styled()
    } else {
        Renderer::plain()
    };
    let mut out = String::new();
    for (i, diag) in diagnostics.iter().enumerate() {
        if i > 0 {
            out.push_str("\n\n");
        }
        out.push_str(&render_one(&renderer, diag, source, path));
    }
    if !out.is_empty() {
        out.push('\n');
    }
    out
}

fn render_one(renderer: &Renderer, diag: &Diagnostic, source: &str, path: &str) -> String {
    let level = match diag.severity {
        Severity::Error => Level::ERROR,
        Severity::Warning => Level::WARNING,
        Severity::Note => Level::NOTE,
    };
    let mut snippet = Snippet::source(source).path(path).annotation(
        AnnotationKind::Primary
            .span(clamp(source, diag.primary.span))
            .label(non_empty(&diag.primary.message)),
    );
    for label in &diag.secondary {
        snippet = snippet.annotation(
            AnnotationKind::Context
                .span(clamp(source, label.span))
                .label(non_empty(&label.message)),
        );
    }
    let mut group: Group<'_> = level.primary_title(diag.message.as_str()).element(snippet);
    if let Some(help) = &diag.help {
        group = group.element(Level::HELP.message(help.as_str()));
    }
    let more;
    if diag.repeats > 0 {
        more = format!("and {} more like it", thousands(diag.repeats));
        group = group.element(Level::NOTE.message(more.as_str()));
    }
    renderer.render(&[group])
}

/// `999999` as `999,999`.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn non_empty(s: &str) -> Option<&str> {
    (!s.is_empty()).then_some(s)
}

/// The span as a range on char boundaries inside `source`.
fn clamp(source: &str, span: Span) -> std::ops::Range<usize> {
    let start = floor_boundary(source, span.start as usize);
    let end = floor_boundary(source, span.end as usize).max(start);
    start..end
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_of_one_error() {
        let src = "T = m *\n";
        let d = Diagnostic::error("expected an expression after `*`", Span::point(7), "here")
            .with_help("finish it");
        let want = "error: expected an expression after `*`\n --> m.erg:1:8\n  |\n1 | T = m *\n  |        ^ here\n  |\n  = help: finish it\n";
        assert_eq!(render(&[d], src, "m.erg", false), want);
    }

    #[test]
    fn severities_separators_and_color() {
        let src = "a\nb";
        let diags = [
            Diagnostic::warning("w", Span::new(0, 1), "x"),
            Diagnostic::note("n", Span::new(2, 3), ""),
        ];
        let plain = render(&diags, src, "p", false);
        assert!(plain.starts_with("warning: w\n"), "{plain}");
        assert!(plain.contains("\n\nnote: n\n --> p:2:1\n"), "{plain}");
        assert!(!plain.contains('\u{1b}'));
        assert!(render(&diags, src, "p", true).contains("\u{1b}["));
        assert_eq!(render(&[], src, "p", false), "");
    }

    #[test]
    fn repeats_are_counted_once() {
        let src = "x = 1";
        let diags = crate::group_repeated((0..1_000_000).map(|i| {
            Diagnostic::error(
                format!("index {i} is out of range"),
                Span::new(0, 1),
                "here",
            )
        }));
        assert_eq!(diags.len(), 1);
        assert_eq!(diags[0].repeats, 999_999);
        let out = render(&diags, src, "p", false);
        assert!(out.contains("= note: and 999,999 more like it"), "{out}");
        assert!(out.starts_with("error: index 0 is out of range\n"), "{out}");
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(123), "123");
        // Another place, or another message, is another diagnostic.
        let two = crate::group_repeated([
            Diagnostic::error("a", Span::new(0, 1), ""),
            Diagnostic::error("a", Span::new(2, 3), ""),
            Diagnostic::error("b", Span::new(0, 1), ""),
            Diagnostic::warning("a", Span::new(0, 1), ""),
        ]);
        assert_eq!(two.len(), 4);
    }

    #[test]
    fn bad_spans_are_clamped() {
        let src = "θ = 1";
        for span in [
            Span::new(1, 2),
            Span::new(3, 99),
            Span::point(99),
            Span::point(0),
        ] {
            let out = render(&[Diagnostic::error("e", span, "l")], src, "p", false);
            assert!(out.starts_with("error: e\n"), "{out}");
        }
        let out = render(
            &[Diagnostic::error("e", Span::point(0), "l")],
            "",
            "p",
            false,
        );
        assert!(out.contains("p:1:1"), "{out}");
    }
}
