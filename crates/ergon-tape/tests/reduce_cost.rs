//! `Program::reduce_cost`: the rule table (which programs are rewritten, into what), and the
//! numbers (rewritten against original at random points, JIT against interpreter).

mod common;

use common::{assert_same, eval_both};
use ergon_tape::{Evaluate, Inst, Interpreter, Program, UnaryFn};

const SIN: UnaryFn = UnaryFn::Sin;
const COS: UnaryFn = UnaryFn::Cos;

fn prog(n_inputs: usize, insts: Vec<Inst>, outputs: Vec<u32>) -> Program {
    Program {
        insts,
        n_inputs,
        outputs,
    }
}

fn count(p: &Program, f: UnaryFn) -> usize {
    p.insts
        .iter()
        .filter(|i| matches!(i, Inst::Unary(g, _) if *g == f))
        .count()
}

/// `sin` and `cos` of every pairwise difference of `n` inputs, and `sin` of each input (as a
/// chain of bodies in absolute angles has them), all as outputs.
fn pairwise(n: u32) -> Program {
    let mut insts: Vec<Inst> = (0..n).map(Inst::Input).collect();
    let mut outputs = Vec::new();
    for i in 0..n {
        insts.push(Inst::Unary(SIN, i));
        outputs.push(insts.len() as u32 - 1);
    }
    for i in 0..n {
        for j in i + 1..n {
            insts.push(Inst::Sub(i, j));
            let d = insts.len() as u32 - 1;
            insts.push(Inst::Unary(SIN, d));
            outputs.push(d + 1);
            insts.push(Inst::Unary(COS, d));
            outputs.push(d + 2);
        }
    }
    prog(n as usize, insts, outputs)
}

/// The rule table: each input program with the program `reduce_cost` must make of it.
#[test]
fn rule_table() {
    let cases: Vec<(&str, Program, Program)> = vec![
        (
            // One sin(a - b) alone: four calls to save one; left as it is.
            "a lone difference stays",
            prog(
                2,
                vec![
                    Inst::Input(0),
                    Inst::Input(1),
                    Inst::Sub(0, 1),
                    Inst::Unary(SIN, 2),
                ],
                vec![3],
            ),
            prog(
                2,
                vec![
                    Inst::Input(0),
                    Inst::Input(1),
                    Inst::Sub(0, 1),
                    Inst::Unary(SIN, 2),
                ],
                vec![3],
            ),
        ),
        (
            // sin(-a) = -sin(a) and cos(-a) = cos(a) where sin a and cos a exist anyway.
            "negation folds into the sine and cosine",
            prog(
                1,
                vec![
                    Inst::Input(0),
                    Inst::Unary(SIN, 0),
                    Inst::Unary(COS, 0),
                    Inst::Neg(0),
                    Inst::Unary(SIN, 3),
                    Inst::Unary(COS, 3),
                ],
                vec![1, 2, 4, 5],
            ),
            prog(
                1,
                vec![
                    Inst::Input(0),
                    Inst::Unary(SIN, 0),
                    Inst::Unary(COS, 0),
                    Inst::Neg(1),
                ],
                vec![1, 2, 3, 2],
            ),
        ),
        (
            // Three angles: sin and cos of a-b, a-c, b-c (6 calls) and sin of each (3) become
            // sin and cos of each angle (6 calls) and the addition formulas.
            "pairwise differences of three angles",
            pairwise(3),
            prog(
                3,
                vec![
                    Inst::Input(0),
                    Inst::Input(1),
                    Inst::Input(2),
                    Inst::Unary(SIN, 0),
                    Inst::Unary(SIN, 1),
                    Inst::Unary(SIN, 2),
                    Inst::Unary(COS, 0),
                    Inst::Unary(COS, 1),
                    Inst::Mul(3, 7),   // sin a cos b
                    Inst::Mul(6, 4),   // cos a sin b
                    Inst::Sub(8, 9),   // sin(a - b)
                    Inst::Mul(6, 7),   // cos a cos b
                    Inst::Mul(3, 4),   // sin a sin b
                    Inst::Add(11, 12), // cos(a - b)
                    Inst::Unary(COS, 2),
                    Inst::Mul(3, 14),
                    Inst::Mul(6, 5),
                    Inst::Sub(15, 16), // sin(a - c)
                    Inst::Mul(6, 14),
                    Inst::Mul(3, 5),
                    Inst::Add(18, 19), // cos(a - c)
                    Inst::Mul(4, 14),
                    Inst::Mul(7, 5),
                    Inst::Sub(21, 22), // sin(b - c)
                    Inst::Mul(7, 14),
                    Inst::Mul(4, 5),
                    Inst::Add(24, 25), // cos(b - c)
                ],
                vec![3, 4, 5, 10, 13, 17, 20, 23, 26],
            ),
        ),
        (
            // sin(a + c) for a constant c: cos c and sin c are folded now.
            "a constant operand is folded",
            prog(
                1,
                vec![
                    Inst::Input(0),
                    Inst::Unary(SIN, 0),
                    Inst::Unary(COS, 0),
                    Inst::Const(0.5),
                    Inst::Add(0, 3),
                    Inst::Unary(SIN, 4),
                ],
                vec![1, 2, 5],
            ),
            prog(
                1,
                vec![
                    Inst::Input(0),
                    Inst::Unary(SIN, 0),
                    Inst::Unary(COS, 0),
                    Inst::Const(0.5f64.sin()),
                    Inst::Const(0.5f64.cos()),
                    Inst::Mul(1, 4), // sin a cos c
                    Inst::Mul(2, 3), // cos a sin c
                    Inst::Add(5, 6),
                ],
                vec![1, 2, 7],
            ),
        ),
        (
            // Three divisions by d: one reciprocal and three products; 1/d is the reciprocal.
            "divisions by one denominator share its reciprocal",
            prog(
                3,
                vec![
                    Inst::Input(0),
                    Inst::Input(1),
                    Inst::Input(2),
                    Inst::Div(0, 2),
                    Inst::Div(1, 2),
                    Inst::Const(1.0),
                    Inst::Div(5, 2),
                    Inst::Div(2, 0), // a lone division stays
                ],
                vec![3, 4, 6, 7],
            ),
            prog(
                3,
                vec![
                    Inst::Input(0),
                    Inst::Input(1),
                    Inst::Input(2),
                    Inst::Const(1.0),
                    Inst::Div(3, 2),
                    Inst::Mul(0, 4),
                    Inst::Mul(1, 4),
                    Inst::Div(2, 0),
                ],
                vec![5, 6, 4, 7],
            ),
        ),
    ];
    for (what, input, want) in cases {
        let got = input.reduce_cost();
        assert_eq!(got, want, "{what}");
    }
}

/// Largest difference between `a` and `b` relative to max(|b|, 1): sines and cosines are of
/// order 1, and a difference that cancels to near 0 is exact only to that scale.
fn check_close(what: &str, a: &[f64], b: &[f64]) {
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let err = (x - y).abs() / y.abs().max(1.0);
        assert!(err <= 1e-12, "{what}: output {k}: {x:e} vs {y:e}");
    }
}

struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

#[test]
fn rewritten_programs_agree_with_the_originals_at_random_points() {
    let mut rng = Lcg(6);
    for n in [3u32, 5, 10, 20] {
        let p = pairwise(n);
        let r = p.reduce_cost();
        // 2n calls instead of n + n(n - 1).
        assert_eq!(count(&r, SIN) + count(&r, COS), 2 * n as usize, "n = {n}");
        assert!(count(&p, SIN) + count(&p, COS) > 2 * n as usize);
        let mut orig = Interpreter::new(&p).unwrap();
        for _ in 0..200 {
            let x: Vec<f64> = (0..n).map(|_| rng.uniform(-4.0, 4.0)).collect();
            let mut want = vec![0.0; p.outputs.len()];
            orig.eval(&x, &mut want);
            let (got, jit) = eval_both(&r, &x);
            check_close(&format!("n = {n}"), &got, &want);
            assert_same("jit of the rewritten program", &jit, &got);
        }
    }
}

#[test]
fn nested_sums_and_mixed_uses_agree() {
    // sin/cos of a+b, (a+b)-c, -(b) and a+0.3, with a product of them as output: the
    // rewrite of a+b feeds the rewrite of (a+b)-c.
    let p = prog(
        3,
        vec![
            Inst::Input(0),       // 0 a
            Inst::Input(1),       // 1 b
            Inst::Input(2),       // 2 c
            Inst::Unary(SIN, 0),  // 3
            Inst::Unary(COS, 0),  // 4
            Inst::Unary(SIN, 1),  // 5
            Inst::Unary(COS, 1),  // 6
            Inst::Unary(SIN, 2),  // 7
            Inst::Unary(COS, 2),  // 8
            Inst::Add(0, 1),      // 9  a+b
            Inst::Unary(SIN, 9),  // 10
            Inst::Unary(COS, 9),  // 11
            Inst::Sub(9, 2),      // 12 (a+b)-c
            Inst::Unary(SIN, 12), // 13
            Inst::Unary(COS, 12), // 14
            Inst::Neg(1),         // 15 -b
            Inst::Unary(SIN, 15), // 16
            Inst::Const(0.3),     // 17
            Inst::Add(0, 17),     // 18 a+0.3
            Inst::Unary(COS, 18), // 19
            Inst::Mul(13, 19),    // 20
            Inst::Mul(20, 16),    // 21
        ],
        vec![3, 4, 5, 6, 7, 8, 10, 11, 13, 14, 16, 19, 21],
    );
    let r = p.reduce_cost();
    assert_eq!(count(&r, SIN) + count(&r, COS), 6);
    let mut rng = Lcg(7);
    let mut orig = Interpreter::new(&p).unwrap();
    for _ in 0..500 {
        let x: Vec<f64> = (0..3).map(|_| rng.uniform(-10.0, 10.0)).collect();
        let mut want = vec![0.0; p.outputs.len()];
        orig.eval(&x, &mut want);
        let (got, jit) = eval_both(&r, &x);
        check_close("nested", &got, &want);
        assert_same("jit", &jit, &got);
    }
}

#[test]
fn shared_reciprocals_agree_with_the_divisions() {
    // x_k / (x_0 + x_1) and x_k / x_2 for every k: two shared denominators.
    let mut insts: Vec<Inst> = (0..6).map(Inst::Input).collect();
    insts.push(Inst::Add(0, 1)); // 6
    let mut outputs = Vec::new();
    for k in 0..6 {
        insts.push(Inst::Div(k, 6));
        outputs.push(insts.len() as u32 - 1);
        insts.push(Inst::Div(k, 2));
        outputs.push(insts.len() as u32 - 1);
    }
    let p = prog(6, insts, outputs);
    let r = p.reduce_cost();
    let divs = r
        .insts
        .iter()
        .filter(|i| matches!(i, Inst::Div(..)))
        .count();
    assert_eq!(divs, 2);
    let mut rng = Lcg(8);
    let mut orig = Interpreter::new(&p).unwrap();
    for _ in 0..500 {
        let x: Vec<f64> = (0..6).map(|_| rng.uniform(0.1, 50.0)).collect();
        let mut want = vec![0.0; p.outputs.len()];
        orig.eval(&x, &mut want);
        let (got, jit) = eval_both(&r, &x);
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() <= 4.0 * f64::EPSILON * w.abs(),
                "{g:e} vs {w:e}"
            );
        }
        assert_same("jit", &jit, &got);
    }
}

#[test]
fn programs_without_trigonometry_are_only_optimized() {
    let p = prog(
        2,
        vec![
            Inst::Input(0),
            Inst::Input(1),
            Inst::Add(0, 1),
            Inst::Add(1, 0),
            Inst::Mul(2, 3),
        ],
        vec![4],
    );
    assert_eq!(p.reduce_cost(), p.optimize());
}
