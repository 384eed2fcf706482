//! Robustness: whatever the input, parsing must not panic, and every diagnostic must point
//! inside the source on character boundaries (so rendering can show it).

use ergon_syntax::{parse, parse_expr, render, Diagnostic, Span};
use proptest::prelude::*;

const MODEL: &str = include_str!("../../../tests/diagnostics/syntax/valid_model.erg");

fn check_span(src: &str, span: Span, what: &str) -> Result<(), TestCaseError> {
    let (s, e) = (span.start as usize, span.end as usize);
    prop_assert!(
        s <= e && e <= src.len(),
        "{what} {s}..{e} outside 0..{}",
        src.len()
    );
    prop_assert!(
        src.is_char_boundary(s) && src.is_char_boundary(e),
        "{what} {s}..{e} splits a char"
    );
    Ok(())
}

fn check_diags(src: &str, diags: &[Diagnostic]) -> Result<(), TestCaseError> {
    for d in diags {
        check_span(src, d.primary.span, &d.message)?;
        for l in &d.secondary {
            check_span(src, l.span, &l.message)?;
        }
    }
    Ok(())
}

fn check(src: &str) -> Result<(), TestCaseError> {
    let (module, diags) = parse(src);
    check_diags(src, &diags)?;
    for stmt in &module.stmts {
        check_span(src, stmt.span, "statement")?;
        check_span(src, stmt.head_span, "statement head")?;
    }
    let rendered = render(&diags, src, "fuzz.erg", false);
    prop_assert_eq!(rendered.is_empty(), diags.is_empty());
    if let Err(diags) = parse_expr(src) {
        prop_assert!(!diags.is_empty());
        check_diags(src, &diags)?;
    }
    Ok(())
}

/// Characters the language cares about, plus troublemakers: tabs, CR, controls, NUL
/// (rarely, or every case would stop at the NUL check), wide and combining characters.
fn tricky_char() -> impl Strategy<Value = char> {
    prop_oneof![
        8 => prop::sample::select(
            "abqxTVDLPF0123456789.eE+-*/^()[],=<>!'\"#: \n_".chars().collect::<Vec<_>>()
        ),
        2 => prop::sample::select(vec![
            '\t', '\r', '\u{7}', '\u{1b}', 'θ', 'é', '振', '\u{301}', '\u{feff}', '\u{200b}', '°', '$',
        ]),
        1 => any::<char>(),
    ]
}

#[derive(Clone, Debug)]
enum Mutation {
    Insert(usize, char),
    Delete(usize),
    Replace(usize, char),
    DuplicateLine(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), tricky_char()).prop_map(|(i, c)| Mutation::Insert(i, c)),
        any::<usize>().prop_map(Mutation::Delete),
        (any::<usize>(), tricky_char()).prop_map(|(i, c)| Mutation::Replace(i, c)),
        any::<usize>().prop_map(Mutation::DuplicateLine),
    ]
}

fn apply(text: &mut String, m: &Mutation) {
    let boundaries: Vec<usize> = text.char_indices().map(|(i, _)| i).collect();
    let pick = |i: usize| {
        boundaries
            .get(i % boundaries.len().max(1))
            .copied()
            .unwrap_or(0)
    };
    match *m {
        Mutation::Insert(i, c) => {
            let at = if boundaries.is_empty() { 0 } else { pick(i) };
            text.insert(at, c);
        }
        Mutation::Delete(i) if !boundaries.is_empty() => {
            text.remove(pick(i));
        }
        Mutation::Replace(i, c) if !boundaries.is_empty() => {
            let at = pick(i);
            text.remove(at);
            text.insert(at, c);
        }
        Mutation::DuplicateLine(i) => {
            let lines: Vec<&str> = text.split_inclusive('\n').collect();
            if !lines.is_empty() {
                let k = i % lines.len();
                let mut out: String = lines[..=k].concat();
                out.push_str(lines[k]);
                out.push_str(&lines[k + 1..].concat());
                *text = out;
            }
        }
        _ => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_strings_never_panic(s in any::<String>()) {
        check(&s)?;
    }

    #[test]
    fn token_soup_never_panics(chars in prop::collection::vec(tricky_char(), 0..120)) {
        let s: String = chars.into_iter().collect();
        check(&s)?;
    }

    #[test]
    fn mutated_models_never_panic(muts in prop::collection::vec(mutation(), 1..8)) {
        let mut text = MODEL.to_string();
        for m in &muts {
            apply(&mut text, m);
        }
        check(&text)?;
    }
}

#[test]
fn the_unmutated_model_is_clean() {
    let (module, diags) = parse(MODEL);
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(module.stmts.len(), 14);
}
