//! Whole-expression transformations: substitution, expansion, linear coefficients.

use rustc_hash::FxHashMap;

use crate::node::{ExprId, Node};
use crate::pool::{Pool, ONE, ZERO};

/// Positive integer powers of sums above this are left unexpanded: the multinomial blow-up
/// would dwarf anything a caller could use.
const MAX_EXPAND_POWER: i64 = 64;

impl Pool {
    /// Simultaneous substitution: every occurrence of a key of `map` (a symbol or any
    /// subexpression, matched by id) is replaced by its value, and the result re-canonicalized.
    /// Replacements are not substituted again.
    pub fn subs(&mut self, e: ExprId, map: &FxHashMap<ExprId, ExprId>) -> ExprId {
        if map.is_empty() {
            return e;
        }
        // A subtree whose mask misses every key's mask cannot contain a key. A constant key
        // has an empty mask, which disables the shortcut.
        let mut keys = 0u128;
        let mut shortcut = true;
        for &k in map.keys() {
            let m = self.mask(k);
            shortcut &= m != 0;
            keys |= m;
        }
        let mut memo = FxHashMap::default();
        self.subs_rec(e, map, shortcut.then_some(keys), &mut memo)
    }

    fn subs_rec(
        &mut self,
        e: ExprId,
        map: &FxHashMap<ExprId, ExprId>,
        keys: Option<u128>,
        memo: &mut FxHashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&r) = map.get(&e) {
            return r;
        }
        if keys.is_some_and(|k| self.mask(e) & k == 0) {
            return e;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = self.rebuild(e, &mut |p, c| p.subs_rec(c, map, keys, memo));
        memo.insert(e, r);
        r
    }

    /// Distribute products over sums and expand positive integer powers of sums (up to the
    /// 64th), recursively. Only done when a caller asks; memoized for the life of the pool.
    pub fn expand(&mut self, e: ExprId) -> ExprId {
        if let Some(&r) = self.expand_memo.get(&e) {
            return r;
        }
        let inner = self.rebuild(e, &mut |p, c| p.expand(c));
        let r = match self.node(inner).clone() {
            Node::Mul(xs) => {
                let mut acc = vec![ONE];
                for &f in xs.iter() {
                    acc = self.distribute(&acc, f);
                }
                self.sum(&acc)
            }
            Node::Pow(b, x) => match (self.node(b), self.as_number(x).and_then(|n| n.as_integer()))
            {
                (Node::Add(_), Some(n)) if (2..=MAX_EXPAND_POWER).contains(&n) => {
                    let mut acc = vec![ONE];
                    for _ in 0..n {
                        acc = self.distribute(&acc, b);
                    }
                    self.sum(&acc)
                }
                _ => inner,
            },
            _ => inner,
        };
        self.expand_memo.insert(e, r);
        self.expand_memo.insert(r, r);
        r
    }

    /// The terms of `(sum of acc) * f`, with `f` split into its terms if it is a sum.
    fn distribute(&mut self, acc: &[ExprId], f: ExprId) -> Vec<ExprId> {
        let fs: Vec<ExprId> = match self.node(f) {
            Node::Add(ts) => ts.to_vec(),
            _ => vec![f],
        };
        let mut out = Vec::with_capacity(acc.len() * fs.len());
        for &a in acc {
            for &b in &fs {
                out.push(self.mul(a, b));
            }
        }
        // Collect like terms as we go so repeated products stay small.
        let s = self.sum(&out);
        match self.node(s) {
            Node::Add(ts) => ts.to_vec(),
            _ => vec![s],
        }
    }

    /// Write `e` as `a*x + b` with `a` and `b` free of `x`. Tries the expression as built,
    /// then its expansion; `None` if `e` is not linear in `x`.
    pub fn linear_coefficient(&mut self, e: ExprId, x: ExprId) -> Option<(ExprId, ExprId)> {
        if let Some(r) = self.linear(e, x) {
            return Some(r);
        }
        let ex = self.expand(e);
        if ex == e {
            return None;
        }
        self.linear(ex, x)
    }

    fn linear(&mut self, e: ExprId, x: ExprId) -> Option<(ExprId, ExprId)> {
        if e == x {
            return Some((ONE, ZERO));
        }
        if !self.depends_on(e, x) {
            return Some((ZERO, e));
        }
        match self.node(e).clone() {
            Node::Add(ts) => {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                for &t in ts.iter() {
                    let (ta, tb) = self.linear(t, x)?;
                    a.push(ta);
                    b.push(tb);
                }
                Some((self.sum(&a), self.sum(&b)))
            }
            Node::Mul(fs) => {
                let mut dep = None;
                let mut others = Vec::with_capacity(fs.len());
                for &f in fs.iter() {
                    if self.depends_on(f, x) {
                        if dep.is_some() {
                            return None;
                        }
                        dep = Some(f);
                    } else {
                        others.push(f);
                    }
                }
                let (fa, fb) = self.linear(dep?, x)?;
                let k = self.product(&others);
                Some((self.mul(fa, k), self.mul(fb, k)))
            }
            Node::If(c, p, q) if !self.depends_on(c, x) => {
                let (pa, pb) = self.linear(p, x)?;
                let (qa, qb) = self.linear(q, x)?;
                Some((self.ite(c, pa, qa), self.ite(c, pb, qb)))
            }
            _ => None,
        }
    }
}

impl Pool {
    /// A simpler form of `e` for people to read: expand, rewrite `sin(u)^2` as
    /// `1 - cos(u)^2` (so that `sin² + cos²` pairs cancel), expand and collect again. Returns
    /// whichever of `e` and the result has fewer operations, so it never makes things worse.
    /// Only done when a caller asks (printing of derived equations); compiled code uses the
    /// unexpanded DAG.
    pub fn simplify(&mut self, e: ExprId) -> ExprId {
        let expanded = self.expand(e);
        let mut memo = FxHashMap::default();
        let reduced = self.reduce_sin_squares(expanded, &mut memo);
        let r = self.expand(reduced);
        if self.count_ops(&[r]) <= self.count_ops(&[e]) {
            r
        } else {
            e
        }
    }

    fn reduce_sin_squares(&mut self, e: ExprId, memo: &mut FxHashMap<ExprId, ExprId>) -> ExprId {
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let inner = self.rebuild(e, &mut |p, c| p.reduce_sin_squares(c, memo));
        let r = match self.node(inner).clone() {
            Node::Pow(b, x) => match (
                self.node(b).clone(),
                self.as_number(x).and_then(|n| n.as_integer()),
            ) {
                (Node::Fn(crate::Func::Sin, args), Some(n)) if n >= 2 => {
                    let c = self.cos(args[0]);
                    let c2 = self.powi(c, 2);
                    let one_minus = self.sub(ONE, c2);
                    let even = self.powi(one_minus, n / 2);
                    let odd = self.powi(b, n % 2);
                    self.mul(even, odd)
                }
                _ => inner,
            },
            _ => inner,
        };
        memo.insert(e, r);
        r
    }
}
