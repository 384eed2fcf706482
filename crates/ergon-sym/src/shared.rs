//! Names for the shared subexpressions of a set of expressions, so that a DAG whose tree
//! would print as megabytes prints each shared piece once.
//!
//! A printed expression is a tree: a subexpression used twice is written twice, and a DAG of
//! a few thousand nodes (the equations of the DDTS table) unfolds into a tree that prints as
//! 167 MB. [`Pool::shared_names`] picks the subexpressions worth a name: used more than
//! once, and larger than a few nodes as they would print with the names chosen below them.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::node::{ExprId, Node};
use crate::pool::Pool;

/// Subexpressions printed as names, each defined once (see [`Pool::display_named`]).
#[derive(Clone, Debug, Default)]
pub struct SharedNames {
    names: FxHashMap<ExprId, String>,
    /// The named subexpressions, each after every name its definition uses.
    order: Vec<ExprId>,
}

impl SharedNames {
    /// No names: expressions print whole.
    pub fn none() -> Self {
        Self::default()
    }

    /// Whether there are no names.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The name `e` prints as, if any.
    pub fn name(&self, e: ExprId) -> Option<&str> {
        self.names.get(&e).map(String::as_str)
    }

    /// The definitions `(name, expression)`, each after the names it uses; print the
    /// expression with [`Pool::display_definition`].
    pub fn definitions(&self) -> impl Iterator<Item = (&str, ExprId)> + '_ {
        self.order.iter().map(|e| (self.names[e].as_str(), *e))
    }
}

impl Pool {
    /// The number of nodes of `roots` printed as trees (every use of a shared subexpression
    /// counted again), saturating at `u64::MAX`.
    pub fn tree_size(&self, roots: &[ExprId]) -> u64 {
        let (order, _) = self.post_order(roots);
        let mut size: FxHashMap<ExprId, u64> = FxHashMap::default();
        for &e in &order {
            let mut s = 1u64;
            self.node(e)
                .for_each_child(|c| s = s.saturating_add(size[&c]));
            size.insert(e, s);
        }
        roots
            .iter()
            .fold(0u64, |acc, r| acc.saturating_add(size[r]))
    }

    /// Names `PREFIXk` (k = 1, 2, ..., skipping the names of symbols of `roots`) for the
    /// subexpressions of `roots` that are used more than once and would print as at least
    /// `min_size` nodes, their own named subexpressions counted as one node each.
    pub fn shared_names(&self, roots: &[ExprId], min_size: u64, prefix: &str) -> SharedNames {
        let (order, uses) = self.post_order(roots);
        let taken: FxHashSet<&str> = order
            .iter()
            .filter_map(|&e| match self.node(e) {
                Node::Sym(s) => Some(s.as_str()),
                _ => None,
            })
            .collect();
        let mut printed: FxHashMap<ExprId, u64> = FxHashMap::default();
        let mut out = SharedNames::default();
        let mut k = 0usize;
        for &e in &order {
            let node = self.node(e);
            let mut s = 1u64;
            node.for_each_child(|c| {
                let child = if out.names.contains_key(&c) {
                    1
                } else {
                    printed[&c]
                };
                s = s.saturating_add(child);
            });
            printed.insert(e, s);
            let atom = matches!(node, Node::Num(_) | Node::Sym(_));
            if !atom && uses[&e] >= 2 && s >= min_size {
                let name = loop {
                    k += 1;
                    let name = format!("{prefix}{k}");
                    if !taken.contains(name.as_str()) {
                        break name;
                    }
                };
                out.names.insert(e, name);
                out.order.push(e);
            }
        }
        out
    }

    /// The nodes reachable from `roots`, each after its children, and how often each is
    /// used (by a parent, or as a root). Iterative: a DAG may be deeper than the stack.
    fn post_order(&self, roots: &[ExprId]) -> (Vec<ExprId>, FxHashMap<ExprId, u32>) {
        let mut order = Vec::new();
        let mut visited: FxHashSet<ExprId> = FxHashSet::default();
        let mut stack: Vec<(ExprId, bool)> = Vec::new();
        for &r in roots {
            stack.push((r, false));
            while let Some((e, children_done)) = stack.pop() {
                if children_done {
                    order.push(e);
                    continue;
                }
                if !visited.insert(e) {
                    continue;
                }
                // The DAG has no cycles, so a child seen before is finished already.
                stack.push((e, true));
                self.node(e).for_each_child(|c| {
                    if !visited.contains(&c) {
                        stack.push((c, false));
                    }
                });
            }
        }
        let mut uses: FxHashMap<ExprId, u32> = FxHashMap::default();
        for &e in &order {
            self.node(e)
                .for_each_child(|c| *uses.entry(c).or_default() += 1);
        }
        for &r in roots {
            *uses.entry(r).or_default() += 1;
        }
        (order, uses)
    }
}
