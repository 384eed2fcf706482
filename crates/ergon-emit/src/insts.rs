//! One tape instruction as one assignment's right-hand side, in each language, with the
//! tape's exact semantics (the helpers named here are defined by every runtime).

use ergon_tape::{CmpOp, Inst, Program, Reg, UnaryFn};

use crate::Lang;

/// A floating-point literal that reads back as exactly `x`.
pub(crate) fn literal(x: f64, lang: Lang) -> String {
    if x.is_nan() {
        return match lang {
            Lang::C => "NAN".into(),
            Lang::Rust => "f64::NAN".into(),
            Lang::Python => "math.nan".into(),
            Lang::Fortran => "ieee_value(1.0_dp, ieee_quiet_nan)".into(),
        };
    }
    if x.is_infinite() {
        let s = if x < 0.0 { "-" } else { "" };
        return match lang {
            Lang::C => format!("{s}INFINITY"),
            Lang::Rust => format!("{s}f64::INFINITY"),
            Lang::Python => format!("{s}math.inf"),
            Lang::Fortran => format!("{s}ieee_value(1.0_dp, ieee_positive_inf)"),
        };
    }
    // Rust's `{:?}` is the shortest text that reads back as the same double, and always has
    // a point or an exponent, which C, Rust and Python all read as a double.
    let s = format!("{x:?}");
    match lang {
        Lang::Fortran => format!("{s}_dp"),
        _ => s,
    }
}

/// The name of register `r`.
pub(crate) fn reg(r: Reg) -> String {
    format!("r{r}")
}

/// The expression computing `inst`; `input(k)` renders input slot `k`.
pub(crate) fn render(inst: &Inst, lang: Lang, input: &dyn Fn(u32) -> String) -> String {
    use Lang::*;
    let r = |x: Reg| reg(x);
    let truth = |x: Reg| match lang {
        Fortran => format!("{} /= 0.0_dp", r(x)),
        _ => format!("{} != 0.0", r(x)),
    };
    // A boolean as 1.0 or 0.0.
    let boolean = |cond: String| match lang {
        C => format!("({cond}) ? 1.0 : 0.0"),
        Rust => format!("if {cond} {{ 1.0 }} else {{ 0.0 }}"),
        Python => format!("1.0 if {cond} else 0.0"),
        Fortran => format!("merge(1.0_dp, 0.0_dp, {cond})"),
    };
    let call = |f: &str, args: &[String]| match (lang, f) {
        (Rust, _) if f.starts_with("f64::") => format!("{f}({})", args.join(", ")),
        _ => format!("{f}({})", args.join(", ")),
    };
    match *inst {
        Inst::Const(c) => literal(c, lang),
        Inst::Input(k) => input(k),
        Inst::Add(a, b) => format!("{} + {}", r(a), r(b)),
        Inst::Sub(a, b) => format!("{} - {}", r(a), r(b)),
        Inst::Mul(a, b) => format!("{} * {}", r(a), r(b)),
        Inst::Div(a, b) => match lang {
            // Python raises on division by zero; IEEE gives ±inf or NaN.
            Python => call("e_div", &[r(a), r(b)]),
            _ => format!("{} / {}", r(a), r(b)),
        },
        Inst::Neg(a) => format!("-{}", r(a)),
        Inst::Powi(a, n) => call("e_powi", &[r(a), n.to_string()]),
        Inst::Powf(a, b) => match lang {
            C => call("pow", &[r(a), r(b)]),
            Rust => call("f64::powf", &[r(a), r(b)]),
            Python => call("e_pow", &[r(a), r(b)]),
            Fortran => format!("{} ** {}", r(a), r(b)),
        },
        Inst::Unary(f, a) => call(unary_name(f, lang), &[r(a)]),
        Inst::Atan2(y, x) => match lang {
            C | Fortran => call("atan2", &[r(y), r(x)]),
            Rust => call("f64::atan2", &[r(y), r(x)]),
            Python => call("math.atan2", &[r(y), r(x)]),
        },
        Inst::Min(a, b) => call("e_min", &[r(a), r(b)]),
        Inst::Max(a, b) => call("e_max", &[r(a), r(b)]),
        Inst::Sign(a, b) => call("e_sign", &[r(a), r(b)]),
        Inst::Cmp(op, a, b) => {
            let sym = match (op, lang) {
                (CmpOp::Lt, _) => "<",
                (CmpOp::Le, _) => "<=",
                (CmpOp::Gt, _) => ">",
                (CmpOp::Ge, _) => ">=",
                (CmpOp::Eq, _) => "==",
                (CmpOp::Ne, Fortran) => "/=",
                (CmpOp::Ne, _) => "!=",
            };
            boolean(format!("{} {sym} {}", r(a), r(b)))
        }
        Inst::And(a, b) => boolean(match lang {
            C | Rust => format!("{} && {}", truth(a), truth(b)),
            Python => format!("{} and {}", truth(a), truth(b)),
            Fortran => format!("{} .and. {}", truth(a), truth(b)),
        }),
        Inst::Or(a, b) => boolean(match lang {
            C | Rust => format!("{} || {}", truth(a), truth(b)),
            Python => format!("{} or {}", truth(a), truth(b)),
            Fortran => format!("{} .or. {}", truth(a), truth(b)),
        }),
        Inst::Not(a) => boolean(match lang {
            Fortran => format!("{} == 0.0_dp", r(a)),
            _ => format!("{} == 0.0", r(a)),
        }),
        Inst::Select(c, a, b) => match lang {
            C => format!("({}) ? {} : {}", truth(c), r(a), r(b)),
            Rust => format!("if {} {{ {} }} else {{ {} }}", truth(c), r(a), r(b)),
            Python => format!("{} if {} else {}", r(a), truth(c), r(b)),
            Fortran => format!("merge({}, {}, {})", r(a), r(b), truth(c)),
        },
    }
}

fn unary_name(f: UnaryFn, lang: Lang) -> &'static str {
    use UnaryFn::*;
    match lang {
        // C and Fortran share the names of libm, but for two.
        Lang::C | Lang::Fortran => match (f, lang) {
            (Abs, Lang::C) => "fabs",
            (Abs, _) => "abs",
            (Trunc, Lang::C) => "trunc",
            (Trunc, _) => "aint",
            (Sqrt, _) => "sqrt",
            (Sin, _) => "sin",
            (Cos, _) => "cos",
            (Tan, _) => "tan",
            (Exp, _) => "exp",
            (Ln, _) => "log",
            (Atan, _) => "atan",
            (Tanh, _) => "tanh",
        },
        Lang::Rust => match f {
            Sqrt => "f64::sqrt",
            Sin => "f64::sin",
            Cos => "f64::cos",
            Tan => "f64::tan",
            Exp => "f64::exp",
            Ln => "f64::ln",
            Atan => "f64::atan",
            Tanh => "f64::tanh",
            Abs => "f64::abs",
            Trunc => "f64::trunc",
        },
        // math.sqrt, math.log, … raise where IEEE gives NaN or ±inf; the e_ helpers don't.
        Lang::Python => match f {
            Sqrt => "e_sqrt",
            Sin => "e_sin",
            Cos => "e_cos",
            Tan => "e_tan",
            Exp => "e_exp",
            Ln => "e_log",
            Atan => "math.atan",
            Tanh => "math.tanh",
            Abs => "abs",
            Trunc => "e_trunc",
        },
    }
}

/// A short description of what input slot `k` of the dynamics program holds, for comments.
pub(crate) struct Slots<'a> {
    /// Number of coordinates.
    pub n: usize,
    /// Parameter identifiers.
    pub params: &'a [String],
    /// Whether the program has the accelerations among its inputs (the output program).
    pub accel: bool,
}

/// What an input slot refers to.
pub(crate) enum Slot {
    /// Time.
    Time,
    /// State component `i` (positions then velocities).
    State(usize),
    /// Acceleration of coordinate `i`.
    Accel(usize),
    /// Parameter `i`.
    Param(usize),
    /// Mode `i`.
    Mode(usize),
}

impl Slots<'_> {
    /// Classifies input slot `k`.
    pub fn slot(&self, k: u32) -> Slot {
        let k = k as usize;
        let n = self.n;
        let acc = if self.accel { n } else { 0 };
        if k == 0 {
            Slot::Time
        } else if k <= 2 * n {
            Slot::State(k - 1)
        } else if k <= 2 * n + acc {
            Slot::Accel(k - 1 - 2 * n)
        } else if k <= 2 * n + acc + self.params.len() {
            Slot::Param(k - 1 - 2 * n - acc)
        } else {
            Slot::Mode(k - 1 - 2 * n - acc - self.params.len())
        }
    }
}

/// Every register of `p`, in order, as `(register, right-hand side)`.
pub(crate) fn assignments(
    p: &Program,
    lang: Lang,
    input: &dyn Fn(u32) -> String,
) -> Vec<(String, String)> {
    p.insts
        .iter()
        .enumerate()
        .map(|(i, inst)| (reg(i as Reg), render(inst, lang, input)))
        .collect()
}
