//! `constraint` statements: names of scalar, array, family and unnamed constraints, their
//! multipliers in outputs, `init keep`, and the residuals `LHS - RHS`.

use ergon_model::{elaborate, FamilyKind, Model, Unknown};

fn try_model(src: &str) -> Result<Model, String> {
    let (module, diags) = ergon_syntax::parse(src);
    if diags
        .iter()
        .any(|d| d.severity == ergon_syntax::Severity::Error)
    {
        return Err(ergon_syntax::render(&diags, src, "test.erg", false));
    }
    elaborate(&module, src)
        .map(|(m, _)| m)
        .map_err(|d| ergon_syntax::render(&d, src, "test.erg", false))
}

const CHAIN: &str = "
param n = 3, d = 0.5
coord x[1..n] = 0, x[1..n]' = 0
coord z = 0, z' = 0
T = 1/2*sum(x[i]'^2 for i in 1..n) + 1/2*z'^2
constraint link[i in 1..n-1]: x[i+1] - x[i] = d
constraint: z = x[1]
constraint tip: [x[1], z] = [0, 0]
init keep x[1], z'
output lambda_link, lambda_1, tip_y = lambda_tip[2]
";

#[test]
fn constraints_are_named_as_written_with_their_multipliers() {
    let m = try_model(CHAIN).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = m.constraints.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["link[1]", "link[2]", "1", "tip[1]", "tip[2]"]);
    let outputs: Vec<&str> = m.outputs.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        outputs,
        ["lambda_link[1]", "lambda_link[2]", "lambda_1", "tip_y"]
    );
    assert_eq!(m.outputs[0].expr, m.constraints[0].multiplier);
    assert_eq!(m.outputs[3].expr, m.constraints[4].multiplier);
    let fam = m.families.iter().find(|f| f.name == "lambda_link").unwrap();
    assert_eq!(fam.kind, FamilyKind::Multiplier);
    assert_eq!(fam.ranges, vec![(1, 2)]);
    let kept: Vec<Unknown> = m.keep.iter().map(|k| k.0).collect();
    assert_eq!(kept, [Unknown::Position(0), Unknown::Velocity(3)]);
    // link[2] is x[3] - x[2] - d.
    let env = |s| {
        let name = m.pool.symbol_name(s)?;
        Some(match name {
            "x[2]" => 1.0,
            "x[3]" => 3.0,
            "d" => 0.5,
            _ => 0.0,
        })
    };
    assert_eq!(m.pool.eval(m.constraints[1].residual, &env).unwrap(), 1.5);
}

#[test]
fn constraint_errors() {
    let base = "coord x = 0, x' = 0\ncoord y = 1, y' = 0\nT = 1/2*(x'^2 + y'^2)\n";
    for (line, message) in [
        (
            "constraint c: x' = y",
            "involves the velocity `x'`: it is not holonomic",
        ),
        ("constraint c: x'' = y", "involves the acceleration `x''`"),
        (
            "constraint c: t = 1",
            "this constraint involves no coordinate",
        ),
        (
            "constraint c: x = y\nconstraint c: x = 2*y",
            "`lambda_c` is already defined",
        ),
        (
            "param lambda_c = 1\nconstraint c: x = y",
            "`lambda_c` is already defined",
        ),
        (
            "constraint c: x = y\nlet e = lambda_c",
            "may be used only in the output list",
        ),
        ("init keep x", "`init keep` in a model without constraints"),
        ("constraint c: x = y\ninit keep x''", "is an acceleration"),
    ] {
        let Err(err) = try_model(&format!("{base}{line}\n")) else {
            panic!("{line}: no error");
        };
        assert!(err.contains(message), "{line}:\n{err}");
    }
}
