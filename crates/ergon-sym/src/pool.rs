//! The arena and hash-cons table, with the structural queries that need no rewriting.

use rustc_hash::FxHashMap;

use crate::node::{ExprId, Node};
use crate::number::Number;

/// Symbols get bit `k % 128` of a 128-bit dependency mask in creation order `k`, so with at most
/// 128 symbols the mask of a node is exactly its set of free symbols.
const MASK_BITS: u32 = 128;

pub(crate) const ZERO: ExprId = ExprId(0);
pub(crate) const ONE: ExprId = ExprId(1);
pub(crate) const MINUS_ONE: ExprId = ExprId(2);
pub(crate) const HALF: ExprId = ExprId(3);

/// The arena of hash-consed nodes. Every constructor canonicalizes, so two structurally equal
/// expressions built in one pool always get the same [`ExprId`].
///
/// Canonical forms (products and powers are never expanded):
/// - sums and products are flattened; numbers combine (exactly for rationals, falling back to
///   floats on `i64` overflow; a float with an integral value below 2^53 becomes an integer);
/// - like terms collect over their non-numeric part (`2*x + 3*x = 5*x`), like factors add
///   exponents (`x*x^2 = x^3`, `x/x = 1`); `x + 0`, `x*1`, `x^1` are `x`; `x^0` and `0*x` fold;
/// - a numeric multiple of a sum stays (`2*(x + y)`) except as a term of another sum, where it
///   is distributed so that `(x + y) - (x + y)` is 0;
/// - `(x^a)^b = x^(a*b)` and `(x*y)^b = x^b*y^b` only for an integer `b`;
/// - functions of numbers fold to a number when the result is a finite real (`sqrt(2)` becomes
///   a float; `log(0)` stays); `sqrt(x)` is `x^(1/2)`;
/// - `sin`, `tan`, `atan`, `tanh`, `aint` are odd, `cos` and `abs` even, `sign(-a, b) =
///   sign(a, b)` (oddness in `b` is not used: it fails at `b = 0`); `min`/`max` flatten, drop
///   duplicates and fold their numeric arguments;
/// - `not not c = c`, constant conditions pick a branch, `if c then a else a = a`;
/// - order: sum terms by the id of their non-numeric part, product factors by id, after the
///   numeric coefficient; `and`/`or` operands by id. Argument order never matters.
///
/// Recursive operations (`diff`, `subs`, `expand`, the printers) recurse on the DAG depth,
/// which stays small for expressions a parser can produce.
#[derive(Clone)]
pub struct Pool {
    nodes: Vec<Node>,
    masks: Vec<u128>,
    table: FxHashMap<Node, ExprId>,
    nsyms: u32,
    pub(crate) diff_memo: FxHashMap<(ExprId, ExprId), ExprId>,
    pub(crate) expand_memo: FxHashMap<ExprId, ExprId>,
    dep_memo: FxHashMap<(ExprId, ExprId), bool>,
}

impl Default for Pool {
    fn default() -> Self {
        let mut p = Pool {
            nodes: Vec::new(),
            masks: Vec::new(),
            table: FxHashMap::default(),
            nsyms: 0,
            diff_memo: FxHashMap::default(),
            expand_memo: FxHashMap::default(),
            dep_memo: FxHashMap::default(),
        };
        // Fixed ids for the constants the rewrite rules use constantly.
        for n in [
            Number::int(0),
            Number::int(1),
            Number::int(-1),
            Number::rational(1, 2),
        ] {
            p.intern(Node::Num(n));
        }
        p
    }
}

impl Pool {
    /// An empty pool (holding only a few preallocated constants).
    pub fn new() -> Self {
        Self::default()
    }

    /// The node behind an id.
    ///
    /// # Panics
    /// If `e` comes from another pool with more nodes (a programming error, not user input).
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.index()]
    }

    /// Number of nodes in the pool.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the pool holds no nodes (never true: constants are preallocated).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Store `node` unless an equal node exists; the caller guarantees it is canonical.
    pub(crate) fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.table.get(&node) {
            return id;
        }
        let id = ExprId(u32::try_from(self.nodes.len()).expect("more than 2^32 nodes"));
        let mask = match &node {
            Node::Sym(_) => {
                let bit = self.nsyms % MASK_BITS;
                self.nsyms += 1;
                1u128 << bit
            }
            other => {
                let mut m = 0;
                other.for_each_child(|c| m |= self.masks[c.index()]);
                m
            }
        };
        self.nodes.push(node.clone());
        self.masks.push(mask);
        self.table.insert(node, id);
        id
    }

    /// A constant from an `f64`; an exact integer below 2^53 in magnitude becomes an integer.
    pub fn num(&mut self, x: f64) -> ExprId {
        self.number(Number::float(x))
    }

    /// A constant.
    pub fn number(&mut self, n: Number) -> ExprId {
        self.intern(Node::Num(n))
    }

    /// The integer `n`.
    pub fn int(&mut self, n: i64) -> ExprId {
        self.number(Number::int(n))
    }

    /// The exact rational `p/q`. The caller ensures `q != 0`; a zero denominator gives the
    /// float `p/0.0` (±inf or NaN) rather than a panic.
    pub fn rational(&mut self, p: i64, q: i64) -> ExprId {
        self.number(Number::rational(p, q))
    }

    /// The symbol `name`; the same name always gives the same id.
    pub fn symbol(&mut self, name: &str) -> ExprId {
        self.intern(Node::Sym(name.to_string()))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> ExprId {
        ZERO
    }

    /// The constant 1.
    pub fn one(&mut self) -> ExprId {
        ONE
    }

    /// The number behind `e`, if it is a constant.
    pub fn as_number(&self, e: ExprId) -> Option<&Number> {
        match self.node(e) {
            Node::Num(n) => Some(n),
            _ => None,
        }
    }

    /// Is `e` a symbol?
    pub fn is_symbol(&self, e: ExprId) -> bool {
        matches!(self.node(e), Node::Sym(_))
    }

    /// The name of symbol `e`, if it is one.
    pub fn symbol_name(&self, e: ExprId) -> Option<&str> {
        match self.node(e) {
            Node::Sym(s) => Some(s),
            _ => None,
        }
    }

    /// The symbols `e` depends on, sorted by id, without duplicates.
    pub fn free_symbols(&self, e: ExprId) -> Vec<ExprId> {
        let mut out = Vec::new();
        self.visit(&[e], |p, id| {
            if p.is_symbol(id) {
                out.push(id);
            }
        });
        out.sort_unstable();
        out
    }

    /// Does `e` contain `x` (normally a symbol)? Answered from the dependency masks in O(1)
    /// while the pool has at most 128 symbols; otherwise a memoized walk settles mask
    /// collisions.
    pub fn depends_on(&mut self, e: ExprId, x: ExprId) -> bool {
        if e == x {
            return true;
        }
        let (me, mx) = (self.masks[e.index()], self.masks[x.index()]);
        if me & mx != mx {
            return false;
        }
        let x_is_sym = self.is_symbol(x);
        if x_is_sym && self.nsyms <= MASK_BITS {
            return true;
        }
        self.depends_walk(e, x)
    }

    fn depends_walk(&mut self, e: ExprId, x: ExprId) -> bool {
        if e == x {
            return true;
        }
        let mx = self.masks[x.index()];
        if self.masks[e.index()] & mx != mx {
            return false;
        }
        if let Some(&d) = self.dep_memo.get(&(e, x)) {
            return d;
        }
        let mut kids = Vec::new();
        self.node(e).for_each_child(|c| kids.push(c));
        let d = kids.into_iter().any(|c| self.depends_walk(c, x));
        self.dep_memo.insert((e, x), d);
        d
    }

    /// The dependency mask of a node: a superset of its free symbols, exact with ≤ 128 symbols.
    pub(crate) fn mask(&self, e: ExprId) -> u128 {
        self.masks[e.index()]
    }

    /// Number of distinct operation nodes (everything but constants and symbols) reachable from
    /// `roots`: the size of the DAG a compiler would have to emit.
    pub fn count_ops(&self, roots: &[ExprId]) -> usize {
        let mut n = 0;
        self.visit(roots, |p, id| {
            if !matches!(p.node(id), Node::Num(_) | Node::Sym(_)) {
                n += 1;
            }
        });
        n
    }

    /// Call `f` once on every node reachable from `roots` (iteratively: deep DAGs are fine).
    pub(crate) fn visit(&self, roots: &[ExprId], mut f: impl FnMut(&Pool, ExprId)) {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            f(self, id);
            self.node(id).for_each_child(|c| {
                if !seen[c.index()] {
                    stack.push(c)
                }
            });
        }
    }

    /// Rebuild `e` through the canonicalizing constructors after mapping each child with `f`.
    /// Returns `e` itself when no child changes.
    pub(crate) fn rebuild(
        &mut self,
        e: ExprId,
        f: &mut dyn FnMut(&mut Pool, ExprId) -> ExprId,
    ) -> ExprId {
        let node = self.node(e).clone();
        let mut changed = false;
        let mut g = |p: &mut Pool, c: ExprId| {
            let r = f(p, c);
            changed |= r != c;
            r
        };
        let out = match &node {
            Node::Num(_) | Node::Sym(_) => return e,
            Node::Add(xs) => {
                let v: Vec<_> = xs.iter().map(|&c| g(self, c)).collect();
                changed.then(|| self.sum(&v))
            }
            Node::Mul(xs) => {
                let v: Vec<_> = xs.iter().map(|&c| g(self, c)).collect();
                changed.then(|| self.product(&v))
            }
            Node::Fn(func, xs) => {
                let v: Vec<_> = xs.iter().map(|&c| g(self, c)).collect();
                changed.then(|| self.apply(*func, &v))
            }
            Node::Pow(a, b) => {
                let (a, b) = (g(self, *a), g(self, *b));
                changed.then(|| self.pow(a, b))
            }
            Node::Cmp(op, a, b) => {
                let (a, b) = (g(self, *a), g(self, *b));
                changed.then(|| self.cmp(*op, a, b))
            }
            Node::And(a, b) => {
                let (a, b) = (g(self, *a), g(self, *b));
                changed.then(|| self.and(a, b))
            }
            Node::Or(a, b) => {
                let (a, b) = (g(self, *a), g(self, *b));
                changed.then(|| self.or(a, b))
            }
            Node::Not(a) => {
                let a = g(self, *a);
                changed.then(|| self.not(a))
            }
            Node::If(c, a, b) => {
                let (c, a, b) = (g(self, *c), g(self, *a), g(self, *b));
                changed.then(|| self.ite(c, a, b))
            }
        };
        out.unwrap_or(e)
    }
}
