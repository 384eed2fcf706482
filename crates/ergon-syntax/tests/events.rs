//! `when` statements: conditions, loops, actions, and message interpolations with their spans.

use ergon_syntax::{parse, EventAction, MessagePart, NumberFormat, StmtKind};

fn when(src: &str) -> ergon_syntax::When {
    let (m, d) = parse(src);
    assert!(d.is_empty(), "{d:?}");
    match &m.stmts[0].kind {
        StmtKind::When(w) => w.clone(),
        other => panic!("not an event: {other:?}"),
    }
}

#[test]
fn a_stop_with_a_loop_and_interpolations() {
    let src = "when s[i] > smax for i in 1..6: stop \"actuator {i} at {s[i]:.3} ({t:.2e} s) {{x}} \\\"q\\\"\"\n";
    let w = when(src);
    assert_eq!(w.condition.sexpr(), "(> (index s i) smax)");
    assert_eq!(w.loops.len(), 1);
    assert_eq!(w.loops[0].var.as_ref().unwrap().name, "i");
    let EventAction::Stop(m) = &w.action else {
        panic!("not a stop")
    };
    assert_eq!(
        &src[m.span.range()],
        "\"actuator {i} at {s[i]:.3} ({t:.2e} s) {{x}} \\\"q\\\"\""
    );
    let texts: Vec<String> = m
        .parts
        .iter()
        .map(|p| match p {
            MessagePart::Text(s) => format!("T({s})"),
            // Spans point into the file: the value, and the braces around it.
            MessagePart::Value { expr, format, span } => format!(
                "V({}|{}|{format:?}|{})",
                expr.sexpr(),
                &src[expr.span.range()],
                &src[span.range()]
            ),
        })
        .collect();
    assert_eq!(
        texts,
        [
            "T(actuator )",
            "V(i|i|Shortest|{i})",
            "T( at )",
            "V((index s i)|s[i]|Fixed(3)|{s[i]:.3})",
            "T( ()",
            "V(t|t|Scientific(2)|{t:.2e})",
            "T( s) {x} \"q\")",
        ]
    );
}

#[test]
fn a_set_with_several_assignments() {
    let w = when("when x < 0 and x' < 0: set x' = -e*x', p = 0\n");
    assert_eq!(w.condition.sexpr(), "(and (< x 0) (< x' 0))");
    let EventAction::Set(items) = &w.action else {
        panic!("not a set")
    };
    let pairs: Vec<(String, String)> = items
        .iter()
        .map(|a| (a.target.sexpr(), a.value.sexpr()))
        .collect();
    assert_eq!(
        pairs,
        [
            ("x'".to_string(), "(* (- e) x')".to_string()),
            ("p".to_string(), "0".to_string())
        ]
    );
}

#[test]
fn number_formats_write_values() {
    assert_eq!(NumberFormat::Shortest.apply(3.0), "3");
    assert_eq!(NumberFormat::Shortest.apply(0.25), "0.25");
    assert_eq!(NumberFormat::Fixed(3).apply(0.6000000001), "0.600");
    assert_eq!(NumberFormat::Scientific(2).apply(1234.5), "1.23e3");
}

#[test]
fn when_is_a_keyword_and_stop_is_not() {
    // `stop` stays usable as a setting.
    let (m, d) = parse("sim stop = 2\nwhen t > 1: stop \"late\"\n");
    assert!(d.is_empty(), "{d:?}");
    assert_eq!(m.stmts.len(), 2);
    let (_, d) = parse("let when = 1\n");
    assert!(!d.is_empty());
}
