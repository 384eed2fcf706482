//! The `constraint` statement (named, unnamed, families, array equations) and `init keep`,
//! with the syntax errors of their own.

use ergon_syntax::{parse, ConstraintStmt, InitMode, StmtKind};

fn constraint_of(src: &str) -> ConstraintStmt {
    let (module, diags) = parse(src);
    assert!(diags.is_empty(), "{diags:?}");
    match &module.stmts[..] {
        [s] => match &s.kind {
            StmtKind::Constraint(c) => (**c).clone(),
            other => panic!("not a constraint: {other:?}"),
        },
        other => panic!("{} statements", other.len()),
    }
}

fn first_error(src: &str) -> String {
    let (_, diags) = parse(src);
    diags.first().map(|d| d.message.clone()).unwrap_or_default()
}

#[test]
fn named_unnamed_and_family_constraints() {
    let c = constraint_of("constraint rod: x^2 + y^2 = l^2\n");
    let head = c.head.expect("named");
    assert_eq!(head.name.name, "rod");
    assert!(head.ranges.is_empty());
    assert_eq!(c.lhs.sexpr(), "(+ (^ x 2) (^ y 2))");
    assert_eq!(c.rhs.sexpr(), "(^ l 2)");

    let c = constraint_of("constraint: x = t\n");
    assert!(c.head.is_none());

    let c = constraint_of("constraint link[i in 1..n-1]:\n  x[i+1] - x[i] = d\n");
    let head = c.head.expect("named");
    assert_eq!(head.ranges.len(), 1);
    assert_eq!(head.ranges[0].var.as_ref().unwrap().name, "i");

    let c = constraint_of("constraint pin: [r*cos(th), r*sin(th)] = [s, 0]\n");
    assert_eq!(c.lhs.sexpr(), "(vec (* r (cos th)) (* r (sin th)))");
}

#[test]
fn init_keep_lists_positions_and_velocities() {
    let (module, diags) = parse("init keep th, th', x[2]\n");
    assert!(diags.is_empty(), "{diags:?}");
    let StmtKind::Init(i) = &module.stmts[0].kind else {
        panic!("not init")
    };
    assert_eq!(i.mode, InitMode::Keep);
    assert_eq!(i.unknowns.len(), 3);
    assert!(i.equations.is_empty());
}

#[test]
fn constraint_syntax_errors() {
    assert_eq!(
        first_error("constraint rod x^2 = 1\n"),
        "expected `:` after the constraint's name"
    );
    assert_eq!(
        first_error("constraint rod: x^2 == 1\n"),
        "a constraint is written with `=`, not `==`"
    );
    assert_eq!(
        first_error("constraint rod: x^2 + y^2\n"),
        "expected `=` in the constraint"
    );
    assert_eq!(
        first_error("constraint c[1..3]: x = 1\n"),
        "a family of constraints needs an index variable for every range"
    );
    assert_eq!(
        first_error("init keep th : x = 1\n"),
        "`init keep` takes no equations"
    );
    assert_eq!(first_error("constrant rod: x = 1\n"), "unknown statement");
}
