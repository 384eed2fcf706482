//! The libm functions JIT code calls, as `extern "C"` wrappers around the very functions
//! the interpreter calls, so both evaluators run the same machine code for them.

use crate::inst::UnaryFn;
use crate::semantics as s;

/// A libm function imported into JIT code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Libm {
    Sin,
    Cos,
    Tan,
    Exp,
    Log,
    Atan,
    Tanh,
    Pow,
    Atan2,
    Trunc,
}

impl Libm {
    pub(crate) const ALL: [Libm; 10] = [
        Libm::Sin,
        Libm::Cos,
        Libm::Tan,
        Libm::Exp,
        Libm::Log,
        Libm::Atan,
        Libm::Tanh,
        Libm::Pow,
        Libm::Atan2,
        Libm::Trunc,
    ];

    /// The libm function behind a unary instruction, or `None` if it is compiled inline.
    pub(crate) fn for_unary(f: UnaryFn) -> Option<Libm> {
        match f {
            UnaryFn::Sin => Some(Libm::Sin),
            UnaryFn::Cos => Some(Libm::Cos),
            UnaryFn::Tan => Some(Libm::Tan),
            UnaryFn::Exp => Some(Libm::Exp),
            UnaryFn::Ln => Some(Libm::Log),
            UnaryFn::Atan => Some(Libm::Atan),
            UnaryFn::Tanh => Some(Libm::Tanh),
            UnaryFn::Sqrt | UnaryFn::Abs | UnaryFn::Trunc => None,
        }
    }

    /// Number of `f64` arguments.
    pub(crate) fn arity(self) -> usize {
        match self {
            Libm::Pow | Libm::Atan2 => 2,
            _ => 1,
        }
    }

    /// The symbol JIT code imports. Prefixed names keep the dynamic-symbol fallback of
    /// cranelift-jit from ever binding a different `sin` than ours.
    pub(crate) fn symbol(self) -> &'static str {
        match self {
            Libm::Sin => "ergon_tape_sin",
            Libm::Cos => "ergon_tape_cos",
            Libm::Tan => "ergon_tape_tan",
            Libm::Exp => "ergon_tape_exp",
            Libm::Log => "ergon_tape_log",
            Libm::Atan => "ergon_tape_atan",
            Libm::Tanh => "ergon_tape_tanh",
            Libm::Pow => "ergon_tape_pow",
            Libm::Atan2 => "ergon_tape_atan2",
            // Cranelift lowers `trunc` to this libcall on x86 without SSE4.1; binding it
            // to Rust's `trunc` keeps that path identical to the interpreter.
            Libm::Trunc => "trunc",
        }
    }

    /// Address of the wrapper.
    pub(crate) fn address(self) -> *const u8 {
        match self {
            Libm::Sin => sin as extern "C" fn(f64) -> f64 as *const u8,
            Libm::Cos => cos as extern "C" fn(f64) -> f64 as *const u8,
            Libm::Tan => tan as extern "C" fn(f64) -> f64 as *const u8,
            Libm::Exp => exp as extern "C" fn(f64) -> f64 as *const u8,
            Libm::Log => log as extern "C" fn(f64) -> f64 as *const u8,
            Libm::Atan => atan as extern "C" fn(f64) -> f64 as *const u8,
            Libm::Tanh => tanh as extern "C" fn(f64) -> f64 as *const u8,
            Libm::Pow => pow as extern "C" fn(f64, f64) -> f64 as *const u8,
            Libm::Atan2 => atan2 as extern "C" fn(f64, f64) -> f64 as *const u8,
            Libm::Trunc => trunc as extern "C" fn(f64) -> f64 as *const u8,
        }
    }
}

extern "C" fn sin(x: f64) -> f64 {
    s::unary(UnaryFn::Sin, x)
}
extern "C" fn cos(x: f64) -> f64 {
    s::unary(UnaryFn::Cos, x)
}
extern "C" fn tan(x: f64) -> f64 {
    s::unary(UnaryFn::Tan, x)
}
extern "C" fn exp(x: f64) -> f64 {
    s::unary(UnaryFn::Exp, x)
}
extern "C" fn log(x: f64) -> f64 {
    s::unary(UnaryFn::Ln, x)
}
extern "C" fn atan(x: f64) -> f64 {
    s::unary(UnaryFn::Atan, x)
}
extern "C" fn tanh(x: f64) -> f64 {
    s::unary(UnaryFn::Tanh, x)
}
extern "C" fn trunc(x: f64) -> f64 {
    s::unary(UnaryFn::Trunc, x)
}
extern "C" fn pow(a: f64, b: f64) -> f64 {
    s::powf(a, b)
}
extern "C" fn atan2(y: f64, x: f64) -> f64 {
    s::atan2(y, x)
}
