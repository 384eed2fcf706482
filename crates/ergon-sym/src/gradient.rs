//! Reverse-mode differentiation: the partial derivatives of one expression with respect to
//! many symbols in one backward sweep.
//!
//! [`Pool::diff`] works forward: each symbol costs a pass over the part of the DAG that
//! depends on it, and a Lagrangian whose every term depends on the same few coordinates (the
//! six of a rigid body carried by six actuators) is traversed once per coordinate, with
//! derivative expressions that share little with each other. The backward sweep computes one
//! adjoint per node, ∂e/∂node, shared by every symbol below that node, so the gradient costs
//! a small multiple of the expression itself however many symbols there are.

use rustc_hash::FxHashMap;

use crate::node::{ExprId, Node};
use crate::pool::{Pool, ONE, ZERO};

impl Pool {
    /// `∂e/∂x` for every `x` in `xs` (symbols), equal in value to [`Pool::diff`] of each
    /// wherever every subexpression of `e` is finite. Where a branch that `if`, `min` or
    /// `max` does not select is infinite or NaN, reverse mode multiplies its partial by a
    /// zero selector (NaN), while `diff` selects around it.
    ///
    /// ```
    /// use ergon_sym::Pool;
    /// let mut p = Pool::new();
    /// let (x, y) = (p.symbol("x"), p.symbol("y"));
    /// let s = p.sin(x);
    /// let e = p.mul(s, y); // y*sin(x)
    /// let g = p.gradient(e, &[x, y]);
    /// assert_eq!(g[0], p.diff(e, x));
    /// assert_eq!(g[1], s);
    /// ```
    pub fn gradient(&mut self, e: ExprId, xs: &[ExprId]) -> Vec<ExprId> {
        let want = xs.iter().fold(0u128, |m, &x| m | self.mask(x));
        // The nodes between `e` and the symbols. A node is built after its children, so a
        // larger id is never a child of a smaller one: by decreasing id, every node comes
        // after all of its parents, and its adjoint is complete when it is reached.
        let mut nodes = Vec::new();
        let mut seen = FxHashMap::default();
        let mut stack = vec![e];
        while let Some(id) = stack.pop() {
            if self.mask(id) & want == 0 || seen.insert(id, ()).is_some() {
                continue;
            }
            nodes.push(id);
            self.node(id).for_each_child(|c| stack.push(c));
        }
        nodes.sort_unstable_by(|a, b| b.cmp(a));
        let mut parts: FxHashMap<ExprId, Vec<ExprId>> = FxHashMap::default();
        parts.insert(e, vec![ONE]);
        let mut adjoint: FxHashMap<ExprId, ExprId> = FxHashMap::default();
        for id in nodes {
            let Some(terms) = parts.remove(&id) else {
                continue;
            };
            let a = self.sum(&terms);
            if a == ZERO {
                continue;
            }
            if self.is_symbol(id) {
                adjoint.insert(id, a);
                continue;
            }
            let mut children = Vec::new();
            self.node(id).for_each_child(|c| children.push(c));
            children.sort_unstable();
            let is_sum = matches!(self.node(id), Node::Add(_));
            let mut i = 0;
            while i < children.len() {
                let c = children[i];
                let times = children[i..].iter().take_while(|&&k| k == c).count();
                i += times;
                if self.mask(c) & want == 0 || matches!(self.node(c), Node::Num(_)) {
                    continue;
                }
                // The local partial ∂id/∂c: the chain rule with c's derivative 1 and every
                // other child's 0 (a child that occurs twice is counted twice). For a sum
                // that is the number of times c is a term, without the chain rule's sum
                // over every term (quadratic in a sum of n terms, such as
                // `sum(x[i]'^2 for i in 1..n)`).
                let local = if is_sum {
                    self.int(times as i64)
                } else {
                    self.chain(id, &mut |_, k| if k == c { ONE } else { ZERO })
                };
                if local != ZERO {
                    let t = self.scale(a, local);
                    parts.entry(c).or_default().push(t);
                }
            }
        }
        xs.iter()
            .map(|x| adjoint.get(x).copied().unwrap_or(ZERO))
            .collect()
    }

    /// `a·local`, guarded where `a` is zero outside some branches: forward mode
    /// differentiates inside the branch of an `if` (or a `min`), so an unselected branch's
    /// derivative is never evaluated, but an adjoint multiplied by one would be, and `0·∞`
    /// (the slope of `sqrt(x)` at 0 in `if x > 0 then sqrt(x) else 0`) is NaN. So an adjoint
    /// that is nonzero only under conditions keeps them around its products. An adjoint
    /// with an unconditional part needs no guard: forward mode evaluates that slope too.
    fn scale(&mut self, a: ExprId, local: ExprId) -> ExprId {
        if a == ZERO || local == ZERO {
            return ZERO;
        }
        if let Node::If(c, l1, l2) = self.node(local).clone() {
            let (x, y) = (self.scale(a, l1), self.scale(a, l2));
            return self.ite(c, x, y);
        }
        let t = self.mul(a, local);
        match self.live_when(a) {
            Some(c) => self.ite(c, t, ZERO),
            None => t,
        }
    }

    /// The condition outside which `a` is zero, when it is a conditional (`if c then x
    /// else 0`), a product with one, or a sum of them; `None` for anything else.
    fn live_when(&mut self, a: ExprId) -> Option<ExprId> {
        match self.node(a).clone() {
            Node::If(c, _, b) if b == ZERO => Some(c),
            Node::If(c, x, _) if x == ZERO => Some(self.not(c)),
            Node::Mul(fs) => fs.iter().find_map(|&f| self.live_when(f)),
            Node::Add(ts) => {
                let mut any = None;
                for t in ts.iter() {
                    let c = self.live_when(*t)?;
                    any = Some(match any {
                        Some(prev) => self.or(prev, c),
                        None => c,
                    });
                }
                any
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::node::CmpOp;
    use crate::Pool;

    #[test]
    fn an_unselected_branch_is_not_differentiated() {
        // k*(if x > 0 then sqrt(x) else 0)^2 + x: at x <= 0 the sqrt branch's slope is
        // infinite or NaN, and forward mode never evaluates it.
        let mut p = Pool::new();
        let (x, k) = (p.symbol("x"), p.symbol("k"));
        let zero = p.zero();
        let c = p.cmp(CmpOp::Gt, x, zero);
        let s = p.sqrt(x);
        let b = p.ite(c, s, zero);
        let b2 = p.powi(b, 3);
        let kb = p.mul(k, b2);
        let e = p.add(kb, x);
        let g = p.gradient(e, &[x, k]);
        for xv in [-1.0, 0.0, 4.0] {
            let env = |id| {
                if id == x {
                    Some(xv)
                } else if id == k {
                    Some(2.0)
                } else {
                    None
                }
            };
            let (fwd_x, fwd_k) = (p.diff(e, x), p.diff(e, k));
            for (rev, fwd) in [(g[0], fwd_x), (g[1], fwd_k)] {
                let (a, b) = (p.eval(fwd, &env).unwrap(), p.eval(rev, &env).unwrap());
                assert!(
                    b.is_finite() && (a - b).abs() <= 1e-12 * (1.0 + a.abs()),
                    "{a} vs {b} at x = {xv}"
                );
            }
        }
    }
}
