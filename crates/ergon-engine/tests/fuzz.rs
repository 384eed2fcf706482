//! Fuzzing without panics: arbitrary and mutated model text through the parser, the
//! elaborator and the derivation. A bounded proptest run, part of `cargo test`.

mod common;

use ergon_engine::{Backend, RunOptions};
use proptest::prelude::*;

fn seeds() -> Vec<String> {
    let dir = common::root().join("models");
    let mut out = Vec::new();
    for name in [
        "thesis/sample1.erg",
        "thesis/sample2.erg",
        "double_pendulum.erg",
        "sawtooth.erg",
        "spring_pendulum.erg",
        "cartesian_pendulum.erg",
        "slider_crank.erg",
    ] {
        out.push(std::fs::read_to_string(dir.join(name)).unwrap());
    }
    out
}

/// Everything the front end does with a text; must never panic.
fn front_end(src: &str) {
    if let Ok(loaded) = ergon_engine::load(src) {
        if let Ok(c) = ergon_engine::compile(loaded.model, Backend::Interpreter) {
            let _ = c.prepare(&RunOptions::default());
        }
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Insert(usize, char),
    Delete(usize),
    Replace(usize, char),
    DuplicateLine(usize),
    DeleteLine(usize),
    SwapLines(usize, usize),
}

fn apply(src: &str, muts: &[Mutation]) -> String {
    let mut chars: Vec<char> = src.chars().collect();
    for m in muts {
        let n = chars.len().max(1);
        match *m {
            Mutation::Insert(i, c) => chars.insert(i % (chars.len() + 1), c),
            Mutation::Delete(i) if !chars.is_empty() => {
                chars.remove(i % n);
            }
            Mutation::Replace(i, c) if !chars.is_empty() => chars[i % n] = c,
            Mutation::DuplicateLine(i) | Mutation::DeleteLine(i) | Mutation::SwapLines(i, _) => {
                let text: String = chars.iter().collect();
                let mut lines: Vec<&str> = text.lines().collect();
                if lines.is_empty() {
                    continue;
                }
                let k = i % lines.len();
                match *m {
                    Mutation::DuplicateLine(_) => lines.insert(k, lines[k]),
                    Mutation::DeleteLine(_) => {
                        lines.remove(k);
                    }
                    Mutation::SwapLines(_, j) => {
                        let j = j % lines.len();
                        lines.swap(k, j);
                    }
                    _ => unreachable!(),
                }
                chars = lines.join("\n").chars().collect();
            }
            _ => {}
        }
    }
    chars.into_iter().collect()
}

fn interesting_char() -> impl Strategy<Value = char> {
    prop_oneof![
        prop::sample::select(vec![
            '(', ')', '\'', '=', ',', '+', '-', '*', '/', '^', '[', ']', '#', '"', '\n', ' ', '0',
            '1', '.', 'e', 'x', 'q', 'T', '\0', '\t', 'é', '∂'
        ]),
        any::<char>(),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), interesting_char()).prop_map(|(i, c)| Mutation::Insert(i, c)),
        any::<usize>().prop_map(Mutation::Delete),
        (any::<usize>(), interesting_char()).prop_map(|(i, c)| Mutation::Replace(i, c)),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        any::<usize>().prop_map(Mutation::DeleteLine),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::SwapLines(i, j)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_models_never_panic(seed in 0usize..5, muts in prop::collection::vec(mutation(), 1..8)) {
        let src = apply(&seeds()[seed], &muts);
        front_end(&src);
    }

    #[test]
    fn arbitrary_text_never_panics(src in "\\PC{0,200}") {
        front_end(&src);
    }

    #[test]
    fn statement_soup_never_panics(lines in prop::collection::vec(prop::sample::select(vec![
        "param a = 1", "param a = a", "coord x = 1, x' = 0", "coord x' = 2", "let z = x'", "let z = z'",
        "T = 1/2*x'^2", "V = a*x^2", "D = x''", "L = T", "P = sin(t)*x'", "F(x) = sign(1, x')",
        "F(x) = aint(t/a)", "sim stop = 0", "sim print = 0", "sim method = leans9", "output z, E = T + V",
        "output x''", "title \"t\"", "coord y = 1/0", "param b = sqrt(-1)", "let w = if x > 0 then 1 else w",
    ]), 0..12)) {
        front_end(&lines.join("\n"));
    }
}
