//! Lowering of the symbolic DAG into a tape program.
//!
//! Shared nodes of the DAG become one register each, so common subexpressions are computed
//! once. Discontinuous terms (`abs`, `sign`, `min`, `max`, `aint`, comparisons in `if`) whose
//! arguments change along a trajectory are *frozen*: each reads a discrete mode from an extra
//! input, and its switching quantity becomes an extra output (a guard). The integrator then
//! sees a smooth right-hand side between switches, and locates each switch by root finding on
//! the guards instead of grinding through the jump.

use ergon_sym::{CmpOp as SymCmp, ExprId, Func, Node, Number, Pool};
use ergon_tape::{CmpOp, Inst, Program, Reg, UnaryFn};
use rustc_hash::{FxHashMap, FxHashSet};

/// How a frozen term's mode follows from its guard quantity `g`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DiscKind {
    /// Mode ±1: `+1` when `g >= 0` (Fortran SIGN's rule at zero).
    Sign,
    /// Mode 1 or 0: a comparison `g > 0` (`strict`) or `g >= 0`.
    Bool {
        /// Whether equality counts as false.
        strict: bool,
    },
    /// Mode `trunc(g)` (for `aint`).
    Trunc,
}

impl DiscKind {
    /// The mode that holds at guard quantity `g`.
    pub fn mode_of(self, g: f64) -> f64 {
        match self {
            DiscKind::Sign => {
                if g >= 0.0 {
                    1.0
                } else {
                    -1.0
                }
            }
            DiscKind::Bool { strict } => {
                if g > 0.0 || (!strict && g == 0.0) {
                    1.0
                } else {
                    0.0
                }
            }
            DiscKind::Trunc => g.trunc(),
        }
    }

    /// Distance from the switching surface for the current `mode`: `>= 0` while the mode holds.
    pub fn distance(self, mode: f64, g: f64) -> f64 {
        match self {
            DiscKind::Sign => mode * g,
            DiscKind::Bool { .. } => {
                if mode == 1.0 {
                    g
                } else {
                    -g
                }
            }
            DiscKind::Trunc => {
                let (lo, hi) = if mode > 0.0 {
                    (mode, mode + 1.0)
                } else if mode < 0.0 {
                    (mode - 1.0, mode)
                } else {
                    (-1.0, 1.0)
                };
                (g - lo).min(hi - g)
            }
        }
    }
}

/// One frozen discontinuity of a lowered program.
#[derive(Clone, Debug)]
pub struct Disc {
    /// How its mode follows from its guard.
    pub kind: DiscKind,
    /// The expression that switches, for messages (for example the velocity in `sign(1, q')`).
    pub what: String,
    /// Whether the mode is the sign of a `sign(a, b)` term (a jump, such as Coulomb
    /// friction, which can stick) rather than of `abs`, `min`, `max` or a comparison.
    pub sign_term: bool,
}

/// What a frozen discontinuity switches on, so that a program derived from the same
/// expressions (the Jacobian) can read the mode of the program it differentiates instead of
/// freezing a mode of its own: `abs(x)` and `sign(a, x)` both switch on the sign of `x`, and
/// the derivative of `min(a, b)` is `if a <= b then a' else b'`, which switches with `a <= b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DiscKey {
    /// The sign of an expression.
    Sign(ExprId),
    /// A comparison of two expressions.
    Cmp(SymCmp, ExprId, ExprId),
    /// The choice at argument `k` of a `min`/`max` node with more than two arguments (its
    /// derivative decomposes differently, so nothing else shares it).
    MinMax(ExprId, usize),
    /// The truncation of an expression.
    Trunc(ExprId),
}

/// A lowered program and the layout of its discontinuities.
#[derive(Clone, Debug)]
pub struct Lowered {
    /// The program. Its inputs are the symbols given to [`lower`], then the shared mode
    /// slots of [`lower_shared`], then one per mode of its own.
    /// Its outputs are the roots, then one guard quantity per discontinuity of its own.
    pub program: Program,
    /// The frozen discontinuities of its own, in mode order.
    pub discs: Vec<Disc>,
    /// What each of its own discontinuities switches on, in mode order.
    pub keys: Vec<DiscKey>,
}

/// A symbol the lowering cannot place: it is not among the inputs.
#[derive(Debug, Clone, thiserror::Error)]
#[error("internal error: `{0}` has no input slot")]
pub struct UnboundSymbol(pub String);

/// Lower `roots` to a tape program whose inputs are `inputs` (symbols, in order). Terms that
/// depend on any symbol in `dynamic` and switch are frozen behind modes when `freeze` is set;
/// otherwise they are evaluated directly.
pub fn lower(
    pool: &Pool,
    roots: &[ExprId],
    inputs: &[ExprId],
    dynamic: &[ExprId],
    freeze: bool,
) -> Result<Lowered, UnboundSymbol> {
    lower_shared(
        pool,
        roots,
        inputs,
        dynamic,
        freeze,
        &FxHashMap::default(),
        0,
    )
}

/// [`lower`] for a program that reads the modes of other programs: a frozen term whose
/// [`DiscKey`] is in `shared` reads the input slot given there instead of a mode of its own.
/// The program has `n_shared` input slots after the symbols (the slots of `shared` are among
/// them); its own modes follow.
pub fn lower_shared(
    pool: &Pool,
    roots: &[ExprId],
    inputs: &[ExprId],
    dynamic: &[ExprId],
    freeze: bool,
    shared: &FxHashMap<DiscKey, u32>,
    n_shared: u32,
) -> Result<Lowered, UnboundSymbol> {
    let mut l = Lowerer {
        pool,
        slots: inputs
            .iter()
            .enumerate()
            .map(|(i, &s)| (s, i as u32))
            .collect(),
        dynamic_syms: dynamic.iter().copied().collect(),
        dynamic: FxHashMap::default(),
        frozen_abs: FxHashMap::default(),
        memo: FxHashMap::default(),
        consts: FxHashMap::default(),
        insts: Vec::new(),
        n_inputs: inputs.len() as u32 + n_shared,
        freeze,
        discs: Vec::new(),
        keys: Vec::new(),
        guards: Vec::new(),
        shared,
    };
    let mut outputs = Vec::with_capacity(roots.len());
    for &r in roots {
        // A DAG deeper than any expression (a long `let` chain) is lowered bottom-up first,
        // so that the recursion below meets memoized registers within a few hundred levels.
        let memo = &l.memo;
        for n in pool.deep_nodes(r, |_, n| !memo.contains_key(&n)) {
            l.is_dynamic(n);
            l.has_frozen_abs(n);
            l.expr(n)?;
        }
        outputs.push(l.expr(r)?);
    }
    outputs.extend(l.guards.iter().copied());
    let n_inputs = l.n_inputs as usize + l.discs.len();
    // Mode inputs were numbered from `n_inputs` as they were found.
    let program = Program {
        insts: l.insts,
        n_inputs,
        outputs,
    };
    Ok(Lowered {
        // CSE and dead code, and the cost-lowering rewrites (the addition theorem).
        program: program.reduce_cost(),
        discs: l.discs,
        keys: l.keys,
    })
}

struct Lowerer<'p> {
    pool: &'p Pool,
    slots: FxHashMap<ExprId, u32>,
    dynamic_syms: FxHashSet<ExprId>,
    dynamic: FxHashMap<ExprId, bool>,
    /// Memo of [`Lowerer::has_frozen_abs`].
    frozen_abs: FxHashMap<ExprId, bool>,
    memo: FxHashMap<ExprId, Reg>,
    consts: FxHashMap<u64, Reg>,
    insts: Vec<Inst>,
    n_inputs: u32,
    freeze: bool,
    discs: Vec<Disc>,
    keys: Vec<DiscKey>,
    guards: Vec<Reg>,
    shared: &'p FxHashMap<DiscKey, u32>,
}

impl Lowerer<'_> {
    fn push(&mut self, inst: Inst) -> Reg {
        self.insts.push(inst);
        (self.insts.len() - 1) as Reg
    }

    fn constant(&mut self, x: f64) -> Reg {
        if let Some(&r) = self.consts.get(&x.to_bits()) {
            return r;
        }
        let r = self.push(Inst::Const(x));
        self.consts.insert(x.to_bits(), r);
        r
    }

    /// The operands of `e`'s node, in order.
    fn children(&self, e: ExprId) -> Vec<ExprId> {
        let mut xs = Vec::new();
        self.pool.node(e).for_each_child(|x| xs.push(x));
        xs
    }

    /// Whether `e` changes along a trajectory (depends on a dynamic symbol).
    fn is_dynamic(&mut self, e: ExprId) -> bool {
        if let Some(&d) = self.dynamic.get(&e) {
            return d;
        }
        let d = match self.pool.node(e) {
            Node::Num(_) => false,
            Node::Sym(_) => self.dynamic_syms.contains(&e),
            _ => self.children(e).into_iter().any(|x| self.is_dynamic(x)),
        };
        self.dynamic.insert(e, d);
        d
    }

    /// Whether `e` contains a frozen magnitude (`abs(a)`, or `sign(a, b)`'s `|a|`, with `a`
    /// changing along the trajectory), which the program computes as `mode·a`.
    fn has_frozen_abs(&mut self, e: ExprId) -> bool {
        if !self.freeze {
            return false;
        }
        if let Some(&h) = self.frozen_abs.get(&e) {
            return h;
        }
        let magnitude = match self.pool.node(e) {
            Node::Fn(Func::Abs | Func::Sign, xs) => Some(xs[0]),
            _ => None,
        };
        let h = magnitude.is_some_and(|a| self.frozen(a))
            || self.children(e).into_iter().any(|x| self.has_frozen_abs(x));
        self.frozen_abs.insert(e, h);
        h
    }

    /// The register of the base `b` of a root (`sqrt`, `x^(p/q)` with q > 1, `x^0.5`).
    ///
    /// A frozen magnitude is `mode·a`, which goes negative when `a` crosses zero inside a
    /// step, before the switch is located; so does it when the located state is on the far
    /// side by a rounding. Under a root that is a NaN, and no step across the crossing can be
    /// completed, so that the crossing is never found (an orifice law
    /// `sqrt(2*abs(dp)/rho)*sign(1, dp)` stopped the DDTS table's run as a chamber emptied).
    /// Such a base is clamped at zero: the same value wherever the root is defined, and a
    /// continuous continuation beyond the crossing.
    fn root_base(&mut self, b: ExprId) -> Result<Reg, UnboundSymbol> {
        let rb = self.expr(b)?;
        if self.has_frozen_abs(b) {
            let zero = self.constant(0.0);
            Ok(self.push(Inst::Max(rb, zero)))
        } else {
            Ok(rb)
        }
    }

    /// A new frozen discontinuity with guard quantity `g` (or the shared mode of `key`);
    /// returns the register of its mode.
    fn mode(&mut self, kind: DiscKind, g: Reg, what: ExprId, key: DiscKey) -> Reg {
        if let Some(&slot) = self.shared.get(&key) {
            return self.push(Inst::Input(slot));
        }
        let k = self.discs.len() as u32;
        let what = self.pool.display_brief(what).unwrap_or_else(|| {
            format!(
                "a term too large to print ({} operations)",
                self.pool.count_ops(&[what])
            )
        });
        self.discs.push(Disc {
            kind,
            what,
            sign_term: false,
        });
        self.keys.push(key);
        self.guards.push(g);
        self.push(Inst::Input(self.n_inputs + k))
    }

    fn frozen(&mut self, e: ExprId) -> bool {
        self.freeze && self.is_dynamic(e)
    }

    fn expr(&mut self, e: ExprId) -> Result<Reg, UnboundSymbol> {
        if let Some(&r) = self.memo.get(&e) {
            return Ok(r);
        }
        let r = match self.pool.node(e) {
            Node::Num(n) => self.constant(n.to_f64()),
            Node::Sym(name) => match self.slots.get(&e) {
                Some(&i) => self.push(Inst::Input(i)),
                None => return Err(UnboundSymbol(name.clone())),
            },
            Node::Add(terms) => {
                let terms = terms.to_vec();
                self.sum(&terms)?
            }
            Node::Mul(factors) => {
                let factors = factors.to_vec();
                self.product(&factors, false)?
            }
            Node::Pow(b, x) => {
                let (b, x) = (*b, *x);
                self.power(b, x)?
            }
            Node::Fn(f, args) => {
                let (f, args) = (*f, args.to_vec());
                self.func(e, f, &args)?
            }
            Node::Cmp(op, a, b) => {
                let (op, a, b) = (*op, *a, *b);
                let ra = self.expr(a)?;
                let rb = self.expr(b)?;
                let frozen = self.frozen(e) && !matches!(op, SymCmp::Eq | SymCmp::Ne);
                if frozen {
                    // a op b  <=>  g > 0 (strict) or g >= 0
                    let (g, strict) = match op {
                        SymCmp::Lt => (self.push(Inst::Sub(rb, ra)), true),
                        SymCmp::Le => (self.push(Inst::Sub(rb, ra)), false),
                        SymCmp::Gt => (self.push(Inst::Sub(ra, rb)), true),
                        _ => (self.push(Inst::Sub(ra, rb)), false),
                    };
                    self.mode(DiscKind::Bool { strict }, g, e, DiscKey::Cmp(op, a, b))
                } else {
                    self.push(Inst::Cmp(cmp_op(op), ra, rb))
                }
            }
            Node::And(a, b) => {
                let (a, b) = (*a, *b);
                let (ra, rb) = (self.expr(a)?, self.expr(b)?);
                self.push(Inst::And(ra, rb))
            }
            Node::Or(a, b) => {
                let (a, b) = (*a, *b);
                let (ra, rb) = (self.expr(a)?, self.expr(b)?);
                self.push(Inst::Or(ra, rb))
            }
            Node::Not(a) => {
                let a = *a;
                let ra = self.expr(a)?;
                self.push(Inst::Not(ra))
            }
            Node::If(c, a, b) => {
                let (c, a, b) = (*c, *a, *b);
                let rc = self.expr(c)?;
                let ra = self.expr(a)?;
                let rb = self.expr(b)?;
                self.push(Inst::Select(rc, ra, rb))
            }
        };
        self.memo.insert(e, r);
        Ok(r)
    }

    /// Sum with subtraction for negative terms: `a - 2*b` rather than `a + (-2)*b`.
    fn sum(&mut self, terms: &[ExprId]) -> Result<Reg, UnboundSymbol> {
        let mut acc: Option<Reg> = None;
        // Positive terms first, so that the first operation is not a negation.
        let mut ordered: Vec<(bool, ExprId)> =
            terms.iter().map(|&t| (self.negative_term(t), t)).collect();
        ordered.sort_by_key(|(neg, _)| *neg);
        for (neg, t) in ordered {
            let r = if neg { self.negated(t)? } else { self.expr(t)? };
            acc = Some(match (acc, neg) {
                (None, false) => r,
                (None, true) => self.push(Inst::Neg(r)),
                (Some(a), false) => self.push(Inst::Add(a, r)),
                (Some(a), true) => self.push(Inst::Sub(a, r)),
            });
        }
        Ok(acc.unwrap_or_else(|| self.constant(0.0)))
    }

    fn negative_term(&self, t: ExprId) -> bool {
        match self.pool.node(t) {
            Node::Num(n) => n.to_f64() < 0.0,
            Node::Mul(fs) => matches!(self.pool.node(fs[0]), Node::Num(n) if n.to_f64() < 0.0),
            _ => false,
        }
    }

    /// The register of `-t` for a negative term `t`.
    fn negated(&mut self, t: ExprId) -> Result<Reg, UnboundSymbol> {
        match self.pool.node(t) {
            Node::Num(n) => {
                let x = -n.to_f64();
                Ok(self.constant(x))
            }
            Node::Mul(fs) => {
                let fs = fs.to_vec();
                self.product(&fs, true)
            }
            _ => unreachable!("negated() is called on negative terms only"),
        }
    }

    /// Product as `c * num / den`; with `negate`, the numeric coefficient's sign is flipped.
    fn product(&mut self, factors: &[ExprId], negate: bool) -> Result<Reg, UnboundSymbol> {
        let mut coeff = 1.0;
        let mut num = Vec::new();
        let mut den = Vec::new();
        for &f in factors {
            match self.pool.node(f) {
                Node::Num(n) => coeff *= n.to_f64(),
                Node::Pow(b, x) => match self.pool.as_number(*x) {
                    Some(Number::Rational(p, q)) if *p < 0 => {
                        den.push(self.power_abs(*b, -*p, *q)?)
                    }
                    _ => num.push(self.expr(f)?),
                },
                _ => num.push(self.expr(f)?),
            }
        }
        if negate {
            coeff = -coeff;
        }
        let mut acc: Option<Reg> = None;
        for r in num {
            acc = Some(match acc {
                None => r,
                Some(a) => self.push(Inst::Mul(a, r)),
            });
        }
        let mut denom: Option<Reg> = None;
        for r in den {
            denom = Some(match denom {
                None => r,
                Some(a) => self.push(Inst::Mul(a, r)),
            });
        }
        let mut value = match (acc, coeff) {
            (None, c) => self.constant(c),
            (Some(a), 1.0) => a,
            (Some(a), -1.0) => self.push(Inst::Neg(a)),
            (Some(a), c) => {
                let rc = self.constant(c);
                self.push(Inst::Mul(rc, a))
            }
        };
        if let Some(d) = denom {
            value = self.push(Inst::Div(value, d));
        }
        Ok(value)
    }

    /// `b^(p/q)` for p > 0.
    fn power_abs(&mut self, b: ExprId, p: i64, q: i64) -> Result<Reg, UnboundSymbol> {
        let rb = if q == 1 {
            self.expr(b)?
        } else {
            self.root_base(b)?
        };
        Ok(match (p, q) {
            (p, 1) => self.powi(rb, p),
            (1, 2) => self.push(Inst::Unary(UnaryFn::Sqrt, rb)),
            (p, 2) => {
                let s = self.push(Inst::Unary(UnaryFn::Sqrt, rb));
                self.powi(s, p)
            }
            (p, q) => {
                let x = self.constant(p as f64 / q as f64);
                self.push(Inst::Powf(rb, x))
            }
        })
    }

    fn powi(&mut self, r: Reg, p: i64) -> Reg {
        match p {
            1 => r,
            2 => self.push(Inst::Mul(r, r)),
            p => self.push(Inst::Powi(
                r,
                p.clamp(i32::MIN as i64, i32::MAX as i64) as i32,
            )),
        }
    }

    fn power(&mut self, b: ExprId, x: ExprId) -> Result<Reg, UnboundSymbol> {
        match self.pool.as_number(x) {
            Some(Number::Rational(p, q)) if *p > 0 => {
                let (p, q) = (*p, *q);
                self.power_abs(b, p, q)
            }
            Some(Number::Rational(p, q)) => {
                let (p, q) = (*p, *q);
                let d = self.power_abs(b, -p, q)?;
                let one = self.constant(1.0);
                Ok(self.push(Inst::Div(one, d)))
            }
            other => {
                // A fractional constant exponent is a root, whose base is guarded like one.
                let fractional = other.is_some_and(|v| v.to_f64().fract() != 0.0);
                let rb = if fractional {
                    self.root_base(b)?
                } else {
                    self.expr(b)?
                };
                let rx = self.expr(x)?;
                Ok(self.push(Inst::Powf(rb, rx)))
            }
        }
    }

    fn func(&mut self, e: ExprId, f: Func, args: &[ExprId]) -> Result<Reg, UnboundSymbol> {
        let unary = |u: UnaryFn| Some(u);
        let simple = match f {
            Func::Sin => unary(UnaryFn::Sin),
            Func::Cos => unary(UnaryFn::Cos),
            Func::Tan => unary(UnaryFn::Tan),
            Func::Exp => unary(UnaryFn::Exp),
            Func::Log => unary(UnaryFn::Ln),
            Func::Sqrt => unary(UnaryFn::Sqrt),
            Func::Atan => unary(UnaryFn::Atan),
            Func::Tanh => unary(UnaryFn::Tanh),
            _ => None,
        };
        if let Some(u) = simple {
            let a = if u == UnaryFn::Sqrt {
                self.root_base(args[0])?
            } else {
                self.expr(args[0])?
            };
            return Ok(self.push(Inst::Unary(u, a)));
        }
        match f {
            Func::Atan2 => {
                let (y, x) = (self.expr(args[0])?, self.expr(args[1])?);
                Ok(self.push(Inst::Atan2(y, x)))
            }
            Func::Abs => self.abs(args[0]),
            Func::Sign => {
                let mag = self.abs(args[0])?;
                let b = args[1];
                let rb = self.expr(b)?;
                if self.frozen(b) {
                    let before = self.discs.len();
                    let m = self.mode(DiscKind::Sign, rb, b, DiscKey::Sign(b));
                    if let Some(d) = self.discs.get_mut(before) {
                        d.sign_term = true;
                    }
                    Ok(self.push(Inst::Mul(m, mag)))
                } else {
                    Ok(self.push(Inst::Sign(mag, rb)))
                }
            }
            Func::Aint => {
                let a = args[0];
                let ra = self.expr(a)?;
                if self.frozen(a) {
                    Ok(self.mode(DiscKind::Trunc, ra, e, DiscKey::Trunc(a)))
                } else {
                    Ok(self.push(Inst::Unary(UnaryFn::Trunc, ra)))
                }
            }
            Func::Min | Func::Max => {
                let mut acc = self.expr(args[0])?;
                let mut acc_dyn = self.frozen(args[0]);
                for (k, &a) in args.iter().enumerate().skip(1) {
                    let ra = self.expr(a)?;
                    let dynamic = acc_dyn || self.frozen(a);
                    acc = if dynamic {
                        // min: choose acc when a - acc >= 0; max: when acc - a >= 0.
                        let g = if f == Func::Min {
                            self.push(Inst::Sub(ra, acc))
                        } else {
                            self.push(Inst::Sub(acc, ra))
                        };
                        let key = match (args.len(), f) {
                            (2, Func::Min) => DiscKey::Cmp(SymCmp::Le, args[0], args[1]),
                            (2, _) => DiscKey::Cmp(SymCmp::Ge, args[0], args[1]),
                            _ => DiscKey::MinMax(e, k),
                        };
                        let m = self.mode(DiscKind::Bool { strict: false }, g, e, key);
                        self.push(Inst::Select(m, acc, ra))
                    } else if f == Func::Min {
                        self.push(Inst::Min(acc, ra))
                    } else {
                        self.push(Inst::Max(acc, ra))
                    };
                    acc_dyn = dynamic;
                }
                Ok(acc)
            }
            _ => unreachable!("unary functions handled above"),
        }
    }

    fn abs(&mut self, a: ExprId) -> Result<Reg, UnboundSymbol> {
        let ra = self.expr(a)?;
        if self.frozen(a) {
            let m = self.mode(DiscKind::Sign, ra, a, DiscKey::Sign(a));
            Ok(self.push(Inst::Mul(m, ra)))
        } else {
            Ok(self.push(Inst::Unary(UnaryFn::Abs, ra)))
        }
    }
}

fn cmp_op(op: SymCmp) -> CmpOp {
    match op {
        SymCmp::Lt => CmpOp::Lt,
        SymCmp::Le => CmpOp::Le,
        SymCmp::Gt => CmpOp::Gt,
        SymCmp::Ge => CmpOp::Ge,
        SymCmp::Eq => CmpOp::Eq,
        SymCmp::Ne => CmpOp::Ne,
    }
}
