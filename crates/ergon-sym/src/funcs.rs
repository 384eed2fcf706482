//! Canonicalizing constructors for functions, comparisons, logic and `if`.
//!
//! Functions of numeric arguments fold to a number when the result is a finite real (so
//! `sqrt(2)` becomes the float 1.4142135623730951 and `cos(0)` the integer 1); otherwise they
//! stay symbolic. Booleans are the numbers 1 (true) and 0 (false); a number used as a condition
//! is true when nonzero.

use crate::error::SymError;
use crate::node::{CmpOp, ExprId, Func, Node};
use crate::number::Number;
use crate::pool::{Pool, HALF, ONE, ZERO};

/// Fortran `SIGN(a, b)`: `|a|` with the sign of `b`, `+|a|` when `b` is zero (either zero).
pub(crate) fn fortran_sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 || b.is_nan() {
        a.abs()
    } else {
        -a.abs()
    }
}

/// `min(a, rest...) = if a <= min(rest) then a else min(rest)` (and `max` with `>=`): the
/// same case split as the derivative, so a NaN argument behaves the same in both.
fn min_max(args: &[f64], pick_first: impl Fn(f64, f64) -> bool) -> f64 {
    let mut it = args.iter().rev().copied();
    let last = it.next().unwrap_or(f64::NAN);
    it.fold(last, |acc, a| if pick_first(a, acc) { a } else { acc })
}

/// Evaluate a function on numbers. `args` has the function's arity.
pub(crate) fn eval_func(f: Func, args: &[f64]) -> f64 {
    let a = args.first().copied().unwrap_or(f64::NAN);
    match f {
        Func::Sin => a.sin(),
        Func::Cos => a.cos(),
        Func::Tan => a.tan(),
        Func::Exp => a.exp(),
        Func::Log => a.ln(),
        Func::Sqrt => a.sqrt(),
        Func::Atan => a.atan(),
        Func::Atan2 => a.atan2(args.get(1).copied().unwrap_or(f64::NAN)),
        Func::Tanh => a.tanh(),
        Func::Abs => a.abs(),
        Func::Sign => fortran_sign(a, args.get(1).copied().unwrap_or(f64::NAN)),
        Func::Aint => a.trunc(),
        Func::Min => min_max(args, |a, b| a <= b),
        Func::Max => min_max(args, |a, b| a >= b),
    }
}

impl Pool {
    /// `f(args)`, with the arity checked.
    pub fn func(&mut self, f: Func, args: &[ExprId]) -> Result<ExprId, SymError> {
        let ok = match f.arity() {
            Some(n) => args.len() == n,
            None => !args.is_empty(),
        };
        if !ok {
            return Err(SymError::Arity {
                func: f.name(),
                expected: match f.arity() {
                    Some(1) => "1",
                    Some(_) => "2",
                    None => "at least 1",
                },
                got: args.len(),
            });
        }
        Ok(self.apply(f, args))
    }

    /// If `e` is "negative" (a negative number, a product with a negative coefficient, or a sum
    /// whose first non-constant term is one), return `-e` in a form that is not negative, so
    /// that odd and even function rules terminate.
    pub(crate) fn extract_neg(&mut self, e: ExprId) -> Option<ExprId> {
        match self.node(e) {
            Node::Num(n) if n.is_negative() => {
                let n = n.neg();
                Some(self.number(n))
            }
            Node::Mul(xs) if self.as_number(xs[0]).is_some_and(Number::is_negative) => {
                Some(self.neg(e))
            }
            Node::Add(xs) => {
                let first = *xs.iter().find(|&&t| self.as_number(t).is_none())?;
                let lead_negative = match self.node(first) {
                    Node::Mul(fs) => self.as_number(fs[0]).is_some_and(Number::is_negative),
                    _ => false,
                };
                if !lead_negative {
                    return None;
                }
                // Negate term by term so the result is again a sum, now with a positive lead.
                let xs = xs.clone();
                let v: Vec<ExprId> = xs.iter().map(|&t| self.neg(t)).collect();
                Some(self.sum(&v))
            }
            _ => None,
        }
    }

    /// `f(args)` with the arity already checked.
    pub(crate) fn apply(&mut self, f: Func, args: &[ExprId]) -> ExprId {
        match f {
            Func::Sqrt => return self.pow(args[0], HALF),
            Func::Min | Func::Max => return self.min_max(f, args),
            _ => {}
        }
        let nums: Option<Vec<f64>> = args
            .iter()
            .map(|&a| self.as_number(a).map(Number::to_f64))
            .collect();
        if let Some(v) = nums {
            let r = eval_func(f, &v);
            if r.is_finite() {
                return self.num(r);
            }
        }
        let a = args[0];
        match f {
            Func::Sin | Func::Tan | Func::Atan | Func::Tanh | Func::Aint => {
                if let Some(p) = self.extract_neg(a) {
                    let r = self.apply(f, &[p]);
                    return self.neg(r);
                }
            }
            Func::Cos | Func::Abs => {
                if let Some(p) = self.extract_neg(a) {
                    return self.apply(f, &[p]);
                }
                if f == Func::Abs && matches!(self.node(a), Node::Fn(Func::Abs, _)) {
                    return a;
                }
            }
            Func::Sign => {
                // sign(-a, b) = sign(a, b). Oddness in b is not used: it fails at b = 0.
                if let Some(p) = self.extract_neg(a) {
                    return self.apply(f, &[p, args[1]]);
                }
            }
            _ => {}
        }
        self.intern(Node::Fn(f, args.into()))
    }

    fn min_max(&mut self, f: Func, args: &[ExprId]) -> ExprId {
        let mut flat = Vec::with_capacity(args.len());
        let mut best: Option<Number> = None;
        let mut stack: Vec<ExprId> = args.iter().rev().copied().collect();
        while let Some(a) = stack.pop() {
            match self.node(a) {
                Node::Fn(g, xs) if *g == f => stack.extend(xs.iter().rev().copied()),
                Node::Num(n) => {
                    let keep = match &best {
                        None => true,
                        Some(b) => {
                            let o = n.value_cmp(b);
                            if f == Func::Min {
                                o.is_lt()
                            } else {
                                o.is_gt()
                            }
                        }
                    };
                    if keep {
                        best = Some(*n);
                    }
                }
                _ => flat.push(a),
            }
        }
        if let Some(b) = best {
            flat.push(self.number(b));
        }
        flat.sort_unstable();
        flat.dedup();
        if flat.len() == 1 {
            return flat[0];
        }
        self.intern(Node::Fn(f, flat.into()))
    }

    /// `sin(a)`.
    pub fn sin(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Sin, &[a])
    }
    /// `cos(a)`.
    pub fn cos(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Cos, &[a])
    }
    /// `tan(a)`.
    pub fn tan(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Tan, &[a])
    }
    /// `exp(a)`.
    pub fn exp(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Exp, &[a])
    }
    /// `log(a)` (natural).
    pub fn log(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Log, &[a])
    }
    /// `sqrt(a)`, stored as `a^(1/2)`.
    pub fn sqrt(&mut self, a: ExprId) -> ExprId {
        self.pow(a, HALF)
    }
    /// `atan(a)`.
    pub fn atan(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Atan, &[a])
    }
    /// `atan2(y, x)`.
    pub fn atan2(&mut self, y: ExprId, x: ExprId) -> ExprId {
        self.apply(Func::Atan2, &[y, x])
    }
    /// `tanh(a)`.
    pub fn tanh(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Tanh, &[a])
    }
    /// `abs(a)`.
    pub fn abs(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Abs, &[a])
    }
    /// Fortran `sign(a, b)`.
    pub fn sign(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.apply(Func::Sign, &[a, b])
    }
    /// `aint(a)`, truncation toward zero.
    pub fn aint(&mut self, a: ExprId) -> ExprId {
        self.apply(Func::Aint, &[a])
    }

    fn truth(&self, e: ExprId) -> Option<bool> {
        self.as_number(e).map(|n| !n.is_zero())
    }

    fn is_boolean(&self, e: ExprId) -> bool {
        self.node(e).is_boolean()
    }

    fn boolean(b: bool) -> ExprId {
        if b {
            ONE
        } else {
            ZERO
        }
    }

    /// The comparison `a op b`; folds to 1 or 0 when both sides are numbers.
    pub fn cmp(&mut self, op: CmpOp, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_number(a), self.as_number(b)) {
            return Self::boolean(op.apply(x.to_f64(), y.to_f64()));
        }
        self.intern(Node::Cmp(op, a, b))
    }

    /// `a and b`. A constant operand decides or drops out (it drops out only when the other
    /// operand is boolean-valued, so the value stays 0 or 1).
    pub fn and(&mut self, a: ExprId, b: ExprId) -> ExprId {
        match (self.truth(a), self.truth(b)) {
            (Some(x), Some(y)) => return Self::boolean(x && y),
            (Some(false), _) | (_, Some(false)) => return ZERO,
            (Some(true), _) if self.is_boolean(b) => return b,
            (_, Some(true)) if self.is_boolean(a) => return a,
            _ => {}
        }
        if a == b && self.is_boolean(a) {
            return a;
        }
        let (a, b) = (a.min(b), a.max(b));
        self.intern(Node::And(a, b))
    }

    /// `a or b`, with the same constant rules as [`Pool::and`].
    pub fn or(&mut self, a: ExprId, b: ExprId) -> ExprId {
        match (self.truth(a), self.truth(b)) {
            (Some(x), Some(y)) => return Self::boolean(x || y),
            (Some(true), _) | (_, Some(true)) => return ONE,
            (Some(false), _) if self.is_boolean(b) => return b,
            (_, Some(false)) if self.is_boolean(a) => return a,
            _ => {}
        }
        if a == b && self.is_boolean(a) {
            return a;
        }
        let (a, b) = (a.min(b), a.max(b));
        self.intern(Node::Or(a, b))
    }

    /// `not a`; `not not c` is `c` for a boolean-valued `c`.
    pub fn not(&mut self, a: ExprId) -> ExprId {
        if let Some(x) = self.truth(a) {
            return Self::boolean(!x);
        }
        if let Node::Not(c) = self.node(a) {
            if self.is_boolean(*c) {
                return *c;
            }
        }
        self.intern(Node::Not(a))
    }

    /// `if c then a else b`. A constant condition picks a branch, equal branches collapse and
    /// `if not c then a else b` becomes `if c then b else a`.
    pub fn ite(&mut self, c: ExprId, a: ExprId, b: ExprId) -> ExprId {
        if let Some(x) = self.truth(c) {
            return if x { a } else { b };
        }
        if a == b {
            return a;
        }
        if let Node::Not(inner) = self.node(c) {
            let inner = *inner;
            return self.ite(inner, b, a);
        }
        self.intern(Node::If(c, a, b))
    }
}
