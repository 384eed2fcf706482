//! The scalar meaning of every instruction, written once. The interpreter calls these
//! functions directly and the JIT either emits the same IEEE operations or calls
//! `extern "C"` wrappers around these very functions, which is what keeps the two
//! evaluators bit-identical.

use crate::inst::{CmpOp, UnaryFn};

/// `x^n` by left-to-right binary exponentiation over the bits of `|n|` (low bit first):
/// the running square `s` starts at `x`, the product `p` takes the first set bit's `s`
/// as is (no multiplication by 1) and is multiplied by `s` for every later set bit.
/// `n = 0` gives `1.0`; a negative `n` gives `1.0 / x^|n|`.
pub fn powi(x: f64, n: i32) -> f64 {
    let mut e = n.unsigned_abs();
    let mut square = x;
    let mut product: Option<f64> = None;
    while e != 0 {
        if e & 1 == 1 {
            product = Some(match product {
                None => square,
                Some(p) => p * square,
            });
        }
        e >>= 1;
        if e != 0 {
            square = square * square;
        }
    }
    let magnitude = product.unwrap_or(1.0);
    if n < 0 {
        1.0 / magnitude
    } else {
        magnitude
    }
}

/// Fortran `SIGN(a, b)`: `|a|` when `b >= 0` (so also for `b = -0.0`), else `-|a|`.
pub fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 {
        a.abs()
    } else {
        -a.abs()
    }
}

/// Minimum in the IEEE 754-2019 `minimum` sense: NaN if either operand is NaN, and
/// `-0.0` is smaller than `+0.0`. This is also what Cranelift's `fmin` computes, so the
/// JIT can use the native instruction.
pub fn min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a == b {
        // Only ±0 pairs can differ here; prefer the negative one.
        if a.is_sign_negative() {
            a
        } else {
            b
        }
    } else if a < b {
        a
    } else {
        b
    }
}

/// Maximum in the IEEE 754-2019 `maximum` sense: NaN if either operand is NaN, and
/// `+0.0` is larger than `-0.0`.
pub fn max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a == b {
        if a.is_sign_positive() {
            a
        } else {
            b
        }
    } else if a > b {
        a
    } else {
        b
    }
}

/// A comparison as a boolean value (`1.0` or `0.0`).
pub fn cmp(op: CmpOp, a: f64, b: f64) -> f64 {
    let holds = match op {
        CmpOp::Lt => a < b,
        CmpOp::Le => a <= b,
        CmpOp::Gt => a > b,
        CmpOp::Ge => a >= b,
        CmpOp::Eq => a == b,
        CmpOp::Ne => a != b,
    };
    boolean(holds)
}

/// Whether a value counts as true: anything but `±0.0` (NaN is true).
pub fn truth(x: f64) -> bool {
    x != 0.0
}

/// `true` → `1.0`, `false` → `0.0`.
pub fn boolean(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// A one-argument function. The libm ones go through Rust's `f64` methods, which call
/// the platform libm.
pub fn unary(f: UnaryFn, x: f64) -> f64 {
    match f {
        UnaryFn::Sqrt => x.sqrt(),
        UnaryFn::Sin => x.sin(),
        UnaryFn::Cos => x.cos(),
        UnaryFn::Tan => x.tan(),
        UnaryFn::Exp => x.exp(),
        UnaryFn::Ln => x.ln(),
        UnaryFn::Atan => x.atan(),
        UnaryFn::Tanh => x.tanh(),
        UnaryFn::Abs => x.abs(),
        UnaryFn::Trunc => x.trunc(),
    }
}

/// `a^b` (libm `pow`).
pub fn powf(a: f64, b: f64) -> f64 {
    a.powf(b)
}

/// `atan2(y, x)` (libm `atan2`).
pub fn atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}
