//! The `init` statement: both forms, families and loops, and the syntax errors of its own.

use ergon_syntax::{parse, ExprKind, InitMode, StmtKind};

fn init_of(src: &str) -> ergon_syntax::InitStmt {
    let (module, diags) = parse(src);
    assert!(diags.is_empty(), "{diags:?}");
    match &module.stmts[..] {
        [s] => match &s.kind {
            StmtKind::Init(i) => i.clone(),
            other => panic!("not an init statement: {other:?}"),
        },
        other => panic!("{} statements", other.len()),
    }
}

#[test]
fn steady_lists_names_elements_velocities_and_loops() {
    let i = init_of("init steady x, v', p[2], q[i] for i in 1..3, th\n");
    assert_eq!(i.mode, InitMode::Steady);
    let texts: Vec<String> = i.unknowns.iter().map(|u| u.expr.sexpr()).collect();
    assert_eq!(texts, ["x", "v'", "(index p 2)", "(index q i)", "th"]);
    assert_eq!(i.unknowns[3].loops.len(), 1);
    assert!(i
        .unknowns
        .iter()
        .enumerate()
        .all(|(k, u)| u.loops.is_empty() == (k != 3)));
    assert!(i.equations.is_empty());
}

#[test]
fn solve_has_equations_with_loops_and_continuation_lines() {
    let i = init_of("init solve a, b :\n  a^3 + a = 10,\n  F[i]*b = 2 for i in 1..2\n");
    assert_eq!(i.mode, InitMode::Solve);
    assert_eq!(i.unknowns.len(), 2);
    assert_eq!(i.equations.len(), 2);
    assert_eq!(i.equations[0].lhs.sexpr(), "(+ (^ a 3) a)");
    assert_eq!(i.equations[0].rhs.sexpr(), "10");
    assert_eq!(i.equations[1].loops.len(), 1);
    assert!(matches!(i.equations[1].rhs.kind, ExprKind::Number { .. }));
}

#[test]
fn init_is_a_keyword_and_a_statement() {
    let (_, diags) = parse("let init = 1\n");
    assert_eq!(diags.len(), 1);
    assert_eq!(diags[0].message, "expected a name after `let`");
    // A continued line stops before an `init` statement instead of swallowing it.
    let (module, diags) = parse("output x +\ninit steady x\n");
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert!(matches!(module.stmts[..], [ref s] if matches!(s.kind, StmtKind::Init(_))));
}

#[test]
fn errors_of_the_init_statement() {
    let messages =
        |src: &str| -> Vec<String> { parse(src).1.into_iter().map(|d| d.message).collect() };
    assert_eq!(
        messages("init x\n"),
        ["expected `steady`, `solve` or `keep` after `init`"]
    );
    assert_eq!(
        messages("init steady x : x = 1\n"),
        ["`init steady` takes no equations"]
    );
    assert_eq!(
        messages("init solve x\n"),
        ["expected `:` and the equations after the unknowns of `init solve`"]
    );
    assert_eq!(
        messages("init solve x : x^2 == 2\n"),
        ["an equation of `init solve` is written with `=`, not `==`"]
    );
    assert_eq!(
        messages("init steady 2*x\n"),
        ["an unknown of `init` is a name or an element"]
    );
}
