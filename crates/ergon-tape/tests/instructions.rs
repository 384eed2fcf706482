//! Every instruction: interpreter vs JIT vs a direct Rust computation.

mod common;

use common::{run, same, EDGE};
use ergon_tape::{CmpOp, Inst, UnaryFn};

fn check(body: Inst, inputs: &[f64], want: f64) {
    let got = run(inputs.len() as u32, body, inputs);
    assert!(
        same(got, want),
        "{body:?} on {inputs:?}: got {got:e}, want {want:e}"
    );
}

#[test]
fn constants_and_inputs_round_trip_bits() {
    for &c in &EDGE {
        check(Inst::Const(c), &[], c);
        check(Inst::Unary(UnaryFn::Abs, 0), &[c], c.abs());
    }
    // The sign of zero survives, not only the value.
    assert!(run(0, Inst::Const(-0.0), &[]).is_sign_negative());
    check(Inst::Const(0.1), &[], 0.1);
}

#[test]
fn arithmetic_is_ieee_exact() {
    for &a in &EDGE {
        check(Inst::Neg(0), &[a], -a);
        for &b in &EDGE {
            check(Inst::Add(0, 1), &[a, b], a + b);
            check(Inst::Sub(0, 1), &[a, b], a - b);
            check(Inst::Mul(0, 1), &[a, b], a * b);
            check(Inst::Div(0, 1), &[a, b], a / b);
        }
    }
    check(Inst::Add(0, 1), &[0.1, 0.2], 0.30000000000000004);
    check(Inst::Div(0, 1), &[1.0, -0.0], f64::NEG_INFINITY);
    assert!(run(1, Inst::Neg(0), &[0.0]).is_sign_negative());
}

#[test]
fn exact_unary_functions() {
    for &x in &EDGE {
        check(Inst::Unary(UnaryFn::Sqrt, 0), &[x], x.sqrt());
        check(Inst::Unary(UnaryFn::Abs, 0), &[x], x.abs());
        check(Inst::Unary(UnaryFn::Trunc, 0), &[x], x.trunc());
    }
    check(
        Inst::Unary(UnaryFn::Sqrt, 0),
        &[2.0],
        std::f64::consts::SQRT_2,
    );
    // AINT truncates toward zero, keeping the sign of a negative fraction's zero.
    check(Inst::Unary(UnaryFn::Trunc, 0), &[-2.7], -2.0);
    check(Inst::Unary(UnaryFn::Trunc, 0), &[2.7], 2.0);
    check(Inst::Unary(UnaryFn::Trunc, 0), &[-0.3], -0.0);
    assert!(run(1, Inst::Unary(UnaryFn::Trunc, 0), &[-0.3]).is_sign_negative());
    check(
        Inst::Unary(UnaryFn::Trunc, 0),
        &[-4503599627370497.0],
        -4503599627370497.0,
    );
    check(Inst::Unary(UnaryFn::Abs, 0), &[-0.0], 0.0);
}

#[test]
fn libm_functions_match_rust() {
    let xs = [
        0.0,
        -0.0,
        0.5,
        -0.7,
        1.0,
        2.0,
        10.0,
        -30.5,
        1e-8,
        710.0,
        f64::INFINITY,
        f64::NAN,
    ];
    for &x in &xs {
        check(Inst::Unary(UnaryFn::Sin, 0), &[x], x.sin());
        check(Inst::Unary(UnaryFn::Cos, 0), &[x], x.cos());
        check(Inst::Unary(UnaryFn::Tan, 0), &[x], x.tan());
        check(Inst::Unary(UnaryFn::Exp, 0), &[x], x.exp());
        check(Inst::Unary(UnaryFn::Ln, 0), &[x], x.ln());
        check(Inst::Unary(UnaryFn::Atan, 0), &[x], x.atan());
        check(Inst::Unary(UnaryFn::Tanh, 0), &[x], x.tanh());
        for &y in &xs {
            check(Inst::Powf(0, 1), &[x, y], x.powf(y));
            check(Inst::Atan2(0, 1), &[x, y], x.atan2(y));
        }
    }
    // Known values, so the reference itself is checked.
    let close = |got: f64, want: f64| (got - want).abs() <= 2.0 * f64::EPSILON * want.abs();
    assert!(close(
        run(
            1,
            Inst::Unary(UnaryFn::Sin, 0),
            &[std::f64::consts::FRAC_PI_6]
        ),
        0.5
    ));
    assert!(close(
        run(1, Inst::Unary(UnaryFn::Exp, 0), &[1.0]),
        std::f64::consts::E
    ));
    assert!(close(
        run(1, Inst::Unary(UnaryFn::Ln, 0), &[std::f64::consts::E]),
        1.0
    ));
    assert!(close(
        run(2, Inst::Atan2(0, 1), &[1.0, -1.0]),
        3.0 * std::f64::consts::FRAC_PI_4
    ));
    check(Inst::Powf(0, 1), &[2.0, 10.0], 1024.0);
    check(Inst::Unary(UnaryFn::Ln, 0), &[-1.0], f64::NAN);
}

#[test]
fn powi_by_squaring() {
    // Exactly representable powers: any multiplication order gives the same bits.
    for &(x, n, want) in &[
        (2.0, 10, 1024.0),
        (-3.0, 3, -27.0),
        (-1.5, 4, 5.0625),
        (2.0, -3, 0.125),
        (-2.0, -1, -0.5),
        (7.0, 0, 1.0),
        (f64::NAN, 0, 1.0),
        (0.0, 0, 1.0),
        (0.0, -1, f64::INFINITY),
        (-0.0, -1, f64::NEG_INFINITY),
        (-0.0, -2, f64::INFINITY),
        (-0.0, 3, -0.0),
        (2.0, 1023, 8.98846567431158e307),
        (2.0, 1024, f64::INFINITY),
        (2.0, -1022, 2.2250738585072014e-308),
        // 1 / 2^1074 with 2^1074 = inf: the reciprocal form loses the subnormal.
        (2.0, -1074, 0.0),
        (1.0, i32::MIN, 1.0),
        (-1.0, i32::MAX, -1.0),
        (2.0, i32::MIN, 0.0),
    ] {
        check(Inst::Powi(0, n), &[x], want);
    }
    // Negative exponent is the reciprocal of the positive power, bit for bit.
    for &x in &[1.1, -0.37, 3.3, 1e10] {
        for n in 1..=12 {
            let pos = run(1, Inst::Powi(0, n), &[x]);
            check(Inst::Powi(0, -n), &[x], 1.0 / pos);
            assert!(
                (pos - x.powi(n)).abs() <= 8.0 * f64::EPSILON * pos.abs(),
                "{x}^{n}"
            );
        }
        // x^5 = (x^4)·x in that order: p = x, then s = x², s = x⁴, p = x · x⁴.
        check(Inst::Powi(0, 5), &[x], x * ((x * x) * (x * x)));
        check(Inst::Powi(0, 6), &[x], (x * x) * ((x * x) * (x * x)));
    }
}

#[test]
fn min_max_propagate_nan_and_order_zeros() {
    for &a in &EDGE {
        for &b in &EDGE {
            let (want_min, want_max) = if a.is_nan() || b.is_nan() {
                (f64::NAN, f64::NAN)
            } else if a == 0.0 && b == 0.0 {
                let neg = a.is_sign_negative() || b.is_sign_negative();
                let pos = a.is_sign_positive() || b.is_sign_positive();
                (if neg { -0.0 } else { 0.0 }, if pos { 0.0 } else { -0.0 })
            } else {
                (a.min(b), a.max(b))
            };
            check(Inst::Min(0, 1), &[a, b], want_min);
            check(Inst::Max(0, 1), &[a, b], want_max);
        }
    }
    assert!(run(2, Inst::Min(0, 1), &[0.0, -0.0]).is_sign_negative());
    assert!(run(2, Inst::Max(0, 1), &[-0.0, 0.0]).is_sign_positive());
}

#[test]
fn fortran_sign() {
    for &(a, b, want) in &[
        (3.0, 2.0, 3.0),
        (-3.0, 2.0, 3.0),
        (3.0, -2.0, -3.0),
        (-3.0, -2.0, -3.0),
        (-3.0, 0.0, 3.0),
        (-3.0, -0.0, 3.0),
        (3.0, -0.0, 3.0),
        (-0.0, 5.0, 0.0),
        (0.0, -5.0, -0.0),
        (f64::NEG_INFINITY, 1.0, f64::INFINITY),
        (2.0, f64::NAN, -2.0),
        (f64::NAN, 1.0, f64::NAN),
    ] {
        check(Inst::Sign(0, 1), &[a, b], want);
    }
    assert!(run(2, Inst::Sign(0, 1), &[-3.0, -0.0]).is_sign_positive());
    assert!(run(2, Inst::Sign(0, 1), &[0.0, -1.0]).is_sign_negative());
}

#[test]
fn comparisons_follow_ieee() {
    for &a in &EDGE {
        for &b in &EDGE {
            let b2f = |c: bool| if c { 1.0 } else { 0.0 };
            check(Inst::Cmp(CmpOp::Lt, 0, 1), &[a, b], b2f(a < b));
            check(Inst::Cmp(CmpOp::Le, 0, 1), &[a, b], b2f(a <= b));
            check(Inst::Cmp(CmpOp::Gt, 0, 1), &[a, b], b2f(a > b));
            check(Inst::Cmp(CmpOp::Ge, 0, 1), &[a, b], b2f(a >= b));
            check(Inst::Cmp(CmpOp::Eq, 0, 1), &[a, b], b2f(a == b));
            check(Inst::Cmp(CmpOp::Ne, 0, 1), &[a, b], b2f(a != b));
        }
    }
    check(Inst::Cmp(CmpOp::Eq, 0, 1), &[0.0, -0.0], 1.0);
    check(Inst::Cmp(CmpOp::Ne, 0, 1), &[f64::NAN, f64::NAN], 1.0);
    check(Inst::Cmp(CmpOp::Ge, 0, 1), &[f64::NAN, 0.0], 0.0);
}

#[test]
fn logic_treats_nonzero_as_true() {
    // -0.0 is false; NaN and any other nonzero value are true.
    let vals = [
        (0.0, false),
        (-0.0, false),
        (1.0, true),
        (2.5, true),
        (f64::NAN, true),
    ];
    let b2f = |c: bool| if c { 1.0 } else { 0.0 };
    for &(a, ta) in &vals {
        check(Inst::Not(0), &[a], b2f(!ta));
        for &(b, tb) in &vals {
            check(Inst::And(0, 1), &[a, b], b2f(ta && tb));
            check(Inst::Or(0, 1), &[a, b], b2f(ta || tb));
        }
    }
}

#[test]
fn select_picks_by_truth() {
    for &(c, pick_a) in &[
        (0.0, false),
        (-0.0, false),
        (1.0, true),
        (-7.0, true),
        (f64::NAN, true),
    ] {
        let (a, b) = (-0.0, f64::INFINITY);
        check(
            Inst::Select(0, 1, 2),
            &[c, a, b],
            if pick_a { a } else { b },
        );
    }
    // Select passes its operand through untouched, NaN included.
    check(Inst::Select(0, 1, 2), &[1.0, f64::NAN, 2.0], f64::NAN);
}
