//! Numeric evaluation by walking the DAG (for tests and constant folding, not for speed).

use rustc_hash::FxHashMap;

use crate::error::SymError;
use crate::funcs::eval_func;
use crate::node::{ExprId, Node};
use crate::pool::Pool;

fn truth(x: f64) -> bool {
    x != 0.0
}

fn boolean(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

impl Pool {
    /// The value of `e`, with symbol values from `env`. Booleans are 1 and 0; `if` evaluates
    /// only the branch taken. A symbol `env` does not know is an error naming it.
    pub fn eval(&self, e: ExprId, env: &dyn Fn(ExprId) -> Option<f64>) -> Result<f64, SymError> {
        let mut memo = FxHashMap::default();
        self.eval_rec(e, env, &mut memo)
    }

    fn eval_rec(
        &self,
        e: ExprId,
        env: &dyn Fn(ExprId) -> Option<f64>,
        memo: &mut FxHashMap<ExprId, f64>,
    ) -> Result<f64, SymError> {
        if let Some(&v) = memo.get(&e) {
            return Ok(v);
        }
        let mut ev = |c: ExprId| self.eval_rec(c, env, memo);
        let v = match self.node(e) {
            Node::Num(n) => n.to_f64(),
            Node::Sym(name) => env(e).ok_or_else(|| SymError::UnknownSymbol(name.clone()))?,
            Node::Add(xs) => {
                let mut s = 0.0;
                for &x in xs.iter() {
                    s += ev(x)?;
                }
                s
            }
            Node::Mul(xs) => {
                let mut s = 1.0;
                for &x in xs.iter() {
                    s *= ev(x)?;
                }
                s
            }
            Node::Pow(b, x) => {
                let (b, x) = (ev(*b)?, ev(*x)?);
                if x.fract() == 0.0 && x.abs() <= i32::MAX as f64 {
                    b.powi(x as i32)
                } else {
                    b.powf(x)
                }
            }
            Node::Fn(f, xs) => {
                let mut args = Vec::with_capacity(xs.len());
                for &x in xs.iter() {
                    args.push(ev(x)?);
                }
                eval_func(*f, &args)
            }
            Node::Cmp(op, a, b) => boolean(op.apply(ev(*a)?, ev(*b)?)),
            Node::And(a, b) => boolean(truth(ev(*a)?) && truth(ev(*b)?)),
            Node::Or(a, b) => boolean(truth(ev(*a)?) || truth(ev(*b)?)),
            Node::Not(a) => boolean(!truth(ev(*a)?)),
            Node::If(c, a, b) => {
                if truth(ev(*c)?) {
                    ev(*a)?
                } else {
                    ev(*b)?
                }
            }
        };
        memo.insert(e, v);
        Ok(v)
    }
}
