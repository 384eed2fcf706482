//! Shared helpers for the integration tests and the timing example.
#![allow(dead_code)]

use ergon_tape::{CmpOp, Evaluate, Inst, Interpreter, JitFunction, Program, Reg, UnaryFn};

/// Equal bit for bit, except that all NaNs are equal (payloads are unspecified).
pub fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// Asserts `same` elementwise with a readable message.
pub fn assert_same(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (&g, &w)) in got.iter().zip(want).enumerate() {
        assert!(
            same(g, w),
            "{what}: output {k}: got {g:e} ({:#x}), want {w:e} ({:#x})",
            g.to_bits(),
            w.to_bits()
        );
    }
}

/// Evaluates `p` on `inputs` with the interpreter and with the JIT.
pub fn eval_both(p: &Program, inputs: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut interp = Interpreter::new(p).expect("valid program");
    let jit = JitFunction::compile(p).expect("JIT compiles");
    let mut a = vec![0.0; p.outputs.len()];
    let mut b = vec![0.0; p.outputs.len()];
    interp.eval(inputs, &mut a);
    jit.call(inputs, &mut b);
    (a, b)
}

/// A program with `n_inputs` inputs (registers `0..n_inputs`), then `body`, whose
/// last instruction is the single output. Operand `k < n_inputs` in `body` is input `k`.
pub fn single(n_inputs: u32, body: Inst) -> Program {
    let mut insts: Vec<Inst> = (0..n_inputs).map(Inst::Input).collect();
    insts.push(body);
    Program {
        outputs: vec![(insts.len() - 1) as Reg],
        insts,
        n_inputs: n_inputs as usize,
    }
}

/// Evaluates a one-instruction program both ways, checks interpreter == JIT, and
/// returns the common value.
pub fn run(n_inputs: u32, body: Inst, inputs: &[f64]) -> f64 {
    let (a, b) = eval_both(&single(n_inputs, body), inputs);
    assert!(
        same(a[0], b[0]),
        "{body:?} on {inputs:?}: interpreter {:e} vs JIT {:e}",
        a[0],
        b[0]
    );
    a[0]
}

/// Values that exercise the IEEE corner cases.
pub const EDGE: [f64; 14] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1.5,
    -2.5,
    3.7,
    -3.7,
    1e300,
    -1e-300,
    5e-324,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
];

/// A small deterministic generator (xorshift64*), so the example needs no dependencies.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random program shaped like a lowered mechanics expression: trigonometry of the
/// inputs first, then mostly products and sums whose operands are usually recent
/// registers (expression locality) and sometimes any earlier one (shared subterms).
/// Every 8th register is an output.
pub fn random_program(rng: &mut Rng, n_insts: usize, n_inputs: usize) -> Program {
    let mut insts: Vec<Inst> = (0..n_inputs as u32).map(Inst::Input).collect();
    for k in 0..n_inputs as Reg {
        insts.push(Inst::Unary(UnaryFn::Sin, k));
        insts.push(Inst::Unary(UnaryFn::Cos, k));
    }
    let half = insts.len() as Reg;
    insts.push(Inst::Const(0.5));
    insts.push(Inst::Const(2.0));
    // Denominators 2 + cos(x_k) >= 1: with inputs in [-1, 1] no operation below can grow
    // a value past 1, so values stay finite (NaN everywhere would test nothing).
    let denominators = insts.len() as Reg;
    for k in 0..n_inputs {
        insts.push(Inst::Add((n_inputs + 2 * k + 1) as Reg, half + 1));
    }
    let body = insts.len();
    while insts.len() < n_insts {
        let n = insts.len();
        let pick = |rng: &mut Rng| -> Reg {
            let r = if rng.below(5) == 0 {
                rng.below(n)
            } else {
                n - 1 - rng.below(n.min(16))
            };
            // The helper constants and denominators exceed 1: never use them directly.
            if (half as usize..body).contains(&r) {
                rng.below(half as usize) as Reg
            } else {
                r as Reg
            }
        };
        let (a, b) = (pick(rng), pick(rng));
        let inst = match rng.below(21) {
            0..=6 => Inst::Mul(a, b),
            // Sums are halved so that chains of them cannot grow geometrically.
            7..=13 => {
                insts.push(if rng.below(7) < 5 {
                    Inst::Add(a, b)
                } else {
                    Inst::Sub(a, b)
                });
                Inst::Mul(n as Reg, half)
            }
            14 => Inst::Neg(a),
            15 => Inst::Powi(a, 2),
            16 => Inst::Const(rng.unit() * 2.0 - 1.0),
            17 => Inst::Div(a, denominators + rng.below(n_inputs) as Reg),
            18 => Inst::Unary(UnaryFn::Sin, a),
            19 => Inst::Cmp(CmpOp::Lt, a, b),
            _ => Inst::Select(a, a, b),
        };
        insts.push(inst);
    }
    let outputs = (0..insts.len() as Reg).step_by(8).collect();
    Program {
        insts,
        n_inputs,
        outputs,
    }
}
