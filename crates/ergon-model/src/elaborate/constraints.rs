//! `constraint NAME: LHS = RHS` and `init keep ...`: holonomic constraints, each element of
//! an array equation or a family one scalar `g(q, t) = 0` with its Lagrange multiplier
//! `lambda_NAME`, and the initial values the consistent initialization must keep.
//!
//! A constraint may use coordinates, parameters, definitions, inputs and `t`, but no
//! velocity, acceleration or state: a constraint on velocities is not holonomic, and
//! Lagrange's equations of the first kind here are for holonomic ones only.

use ergon_sym::ExprId;
use ergon_syntax::{ConstraintStmt, Ident, InitStmt, Span};

use super::ranges::{element_name, index_tuples};
use super::{array_names, Binding, Ctx, Elaborator};
use crate::value::Val;
use crate::{Constraint, FamilyKind, Model, Unknown};

impl Elaborator<'_> {
    /// One `constraint` statement; `number` counts the unnamed ones from 1 (the name of an
    /// unnamed one).
    pub(super) fn constraint_stmt(&mut self, c: &ConstraintStmt, span: Span, number: usize) {
        let (base, name_span, ranges) = match &c.head {
            Some(h) => (h.name.name.clone(), h.name.span, h.ranges.clone()),
            None => (number.to_string(), span, Vec::new()),
        };
        let fam_dims = if ranges.is_empty() {
            Vec::new()
        } else {
            match c.head.as_ref().and_then(|h| self.head_dims(h)) {
                Some(d) => d,
                None => return,
            }
        };
        let eq_span = c.lhs.span.to(c.rhs.span);
        let mut found: Vec<(Vec<i64>, Val)> = Vec::new();
        let vars: Vec<String> = ranges
            .iter()
            .filter_map(|r| r.var.as_ref().map(|v| v.name.clone()))
            .collect();
        let mut body = |el: &mut Self| -> bool {
            let idx: Vec<i64> = vars
                .iter()
                .filter_map(|v| match el.scope.get(v) {
                    Some(&(Binding::Index(i), _)) => Some(i),
                    _ => None,
                })
                .collect();
            let (Some(l), Some(r)) = (
                el.value(&c.lhs, Ctx::Dynamic),
                el.value(&c.rhs, Ctx::Dynamic),
            ) else {
                return false;
            };
            if el.is_bool(&c.lhs) || el.is_bool(&c.rhs) {
                el.error(
                    eq_span,
                    "a constraint is an equation of numbers, not of conditions",
                    "a comparison",
                )
                .help = Some("write `constraint rod: x^2 + y^2 = l^2`".into());
                return false;
            }
            if l.lens() != r.lens() {
                let shape = |v: &Val| match v.lens().as_slice() {
                    [] => "a scalar".to_string(),
                    [n] => format!("a {n}-vector"),
                    lens => format!(
                        "a {} array",
                        lens.iter()
                            .map(|n| n.to_string())
                            .collect::<Vec<_>>()
                            .join("x")
                    ),
                };
                el.error(
                    eq_span,
                    format!(
                        "the two sides of the constraint differ in shape: {} and {}",
                        shape(&l),
                        shape(&r)
                    ),
                    "not the same shape",
                );
                return false;
            }
            let elems: Vec<ExprId> = l
                .elems
                .iter()
                .zip(&r.elems)
                .map(|(&a, &b)| el.pool.sub(a, b))
                .collect();
            for &g in &elems {
                if !el.check_holonomic(g, eq_span) {
                    return false;
                }
            }
            found.push((
                idx,
                Val {
                    dims: l.dims.clone(),
                    elems,
                },
            ));
            true
        };
        if !self.iterate(&ranges, false, &mut body) || found.is_empty() {
            return;
        }
        let elem_dims = found[0].1.dims.clone();
        if found.iter().any(|(_, v)| v.lens() != found[0].1.lens()) {
            self.error(
                eq_span,
                "the elements of a family of constraints differ in shape",
                "here",
            );
            return;
        }
        let lambda = Model::multiplier_name(&base);
        if self
            .declare(&lambda, name_span, "constraint's multiplier")
            .is_none()
        {
            return;
        }
        let mut dims = fam_dims.clone();
        dims.extend_from_slice(&elem_dims);
        let fam = (!dims.is_empty()).then(|| {
            let ident = Ident {
                name: lambda.clone(),
                span: name_span,
            };
            self.add_family(&ident, FamilyKind::Multiplier, dims.clone())
        });
        let mut k = 0;
        for (idx, v) in found {
            let element = if fam_dims.is_empty() {
                base.clone()
            } else {
                element_name(&base, &idx)
            };
            let names = array_names(&element, &v);
            for (name, &g) in names.into_iter().zip(&v.elems) {
                let multiplier = self.pool.symbol(&Model::multiplier_name(&name));
                let i = self.constraints.len();
                self.constraints.push(Constraint {
                    name,
                    residual: g,
                    multiplier,
                    span,
                });
                match fam {
                    Some(f) => self.fams[f].elems[k] = Some(Binding::Multiplier(i)),
                    None => {
                        self.scope
                            .insert(lambda.clone(), (Binding::Multiplier(i), name_span));
                    }
                }
                k += 1;
            }
        }
        debug_assert!(fam.is_none() || k == index_tuples(&dims).len());
    }

    /// `lambda_rod`: the multiplier's symbol, in the output list only.
    pub(super) fn multiplier_ref(
        &mut self,
        i: usize,
        name: &str,
        primes: u8,
        span: Span,
        ctx: Ctx,
    ) -> Option<ExprId> {
        if primes > 0 {
            self.error(
                span,
                format!("`{name}` is a constraint's multiplier: it has no time derivative here"),
                "a multiplier",
            );
            return None;
        }
        if ctx != Ctx::Output {
            let constraint = self.constraints[i].name.clone();
            self.error(
                span,
                format!("`{name}` is the multiplier of the constraint `{constraint}`: it may be used only in the output list"),
                "a multiplier",
            )
            .help = Some("a multiplier is known only once the accelerations are solved for, together with it".into());
            return None;
        }
        Some(self.constraints[i].multiplier)
    }

    /// A use of `lambda_NAME` before the constraint `NAME` is elaborated (in a definition,
    /// or in a statement above it): reported as a multiplier used outside the outputs.
    pub(super) fn multiplier_used_early(&mut self, name: &str, span: Span) -> bool {
        if !self.multiplier_names.contains(name) {
            return false;
        }
        let constraint = name.strip_prefix("lambda_").unwrap_or(name).to_string();
        self.error(
            span,
            format!("`{name}` is the multiplier of the constraint `{constraint}`: it may be used only in the output list"),
            "a multiplier",
        )
        .help = Some("a multiplier is known only once the accelerations are solved for, together with it".into());
        true
    }

    /// A constraint must be an equation in the coordinates and time only, and involve one.
    fn check_holonomic(&mut self, g: ExprId, span: Span) -> bool {
        // Inputs are symbols here: what they stand for counts too.
        let mut exprs = vec![g];
        for input in &self.inputs {
            if self.pool.depends_on(g, input.symbol) {
                exprs.push(input.value);
            }
        }
        for i in 0..self.coords.len() {
            let (qd, qdd) = (self.coords[i].qd, self.coords[i].qdd);
            for (sym, what) in [(qdd, "acceleration"), (qd, "velocity")] {
                if exprs.iter().any(|&e| self.pool.depends_on(e, sym)) {
                    let name = self.coords[i].name.clone();
                    let primes = if what == "velocity" { "'" } else { "''" };
                    self.error(
                        span,
                        format!("this constraint involves the {what} `{name}{primes}`: it is not holonomic"),
                        format!("uses `{name}{primes}`"),
                    )
                    .help = Some("a constraint is an equation in the coordinates and time (`x^2 + y^2 = l^2`); a velocity constraint such as rolling without slipping is supported only when it integrates to one on positions (`x' = r*th'` is `x = r*th` plus a constant)".into());
                    return false;
                }
            }
        }
        for i in 0..self.states.len() {
            if exprs
                .iter()
                .any(|&e| self.pool.depends_on(e, self.states[i].symbol))
            {
                let name = self.states[i].name.clone();
                self.error(
                    span,
                    format!("this constraint involves the state `{name}`: constraints are on coordinates and time"),
                    format!("uses `{name}`"),
                );
                return false;
            }
        }
        let moves = self
            .coords
            .iter()
            .any(|c| exprs.iter().any(|&e| self.pool.depends_on(e, c.q)));
        if !moves {
            self.error(
                span,
                "this constraint involves no coordinate",
                "no coordinate here",
            )
            .help = Some(
                "a constraint relates coordinates (and time): `constraint rod: x^2 + y^2 = l^2`"
                    .into(),
            );
            return false;
        }
        true
    }

    /// `init keep theta, theta'`: positions and velocities the consistent initialization
    /// keeps as written.
    pub(super) fn keep_stmt(&mut self, stmt: &InitStmt) {
        for u in &stmt.unknowns {
            let mut body = |el: &mut Self| -> bool {
                let Some(found) = el.unknowns_of(&u.expr, false) else {
                    return false;
                };
                for x in found {
                    if !matches!(x, Unknown::Position(_) | Unknown::Velocity(_)) {
                        el.error(u.expr.span, "`init keep` lists initial positions and velocities", "not a coordinate or a velocity")
                            .help = Some("the consistent initialization of the constraints changes only coordinates and velocities".into());
                        return false;
                    }
                    el.keep.push((x, u.expr.span));
                }
                true
            };
            self.iterate(&u.loops, false, &mut body);
        }
    }

    /// `init keep` needs constraints to keep anything from.
    pub(super) fn check_keep(&mut self) {
        if let (Some(&(_, span)), true) = (self.keep.first(), self.constraints.is_empty()) {
            self.error(span, "`init keep` in a model without constraints", "nothing would change it")
                .help = Some("`init keep` names the initial values that the consistent initialization of `constraint` statements must not change".into());
        }
    }
}
