//! Uses of families: `x[i]`, `x[i]'`, a row `K[i]`, a whole family `x`, vector and
//! matrix literals, and the help given when an array is used where a scalar is needed.

use ergon_syntax::{Expr, ExprKind, Ident, Span};

use super::ranges::{element_name, index_tuples};
use super::{label, range_text, Binding, Ctx, Elaborator};
use crate::value::{range_len, shape_text, Val};

impl Elaborator<'_> {
    /// The value of family `f` with leading subscripts `idx` (0-based offsets already
    /// checked), with `primes` time derivatives of each element.
    pub(super) fn family_value(
        &mut self,
        f: usize,
        idx: &[i64],
        primes: u8,
        span: Span,
        ctx: Ctx,
    ) -> Option<Val> {
        let fam = &self.fams[f];
        let mut offsets = Vec::with_capacity(idx.len());
        for (k, &i) in idx.iter().enumerate() {
            offsets.push((i - fam.dims[k].0) as usize);
        }
        let lens: Vec<usize> = fam.dims.iter().map(|&d| range_len(d)).collect();
        let inner: usize = lens[idx.len()..].iter().product();
        let mut start = 0;
        for (k, &o) in offsets.iter().enumerate() {
            start = start * lens[k] + o;
        }
        start *= inner;
        let dims = fam.dims[idx.len()..].to_vec();
        let name = fam.name.clone();
        let bindings: Vec<Option<Binding>> = fam.elems[start..start + inner].to_vec();
        let mut elems = Vec::with_capacity(inner);
        let tuples = index_tuples(&fam.dims.clone());
        for (j, b) in bindings.into_iter().enumerate() {
            let element = element_name(&name, &tuples[start + j]);
            let Some(b) = b else {
                self.error(
                    span,
                    format!("`{element}` is used before its definition"),
                    "not defined yet",
                )
                .help =
                    Some("an element of a `let` family may use only the elements before it".into());
                return None;
            };
            elems.push(self.bound(b, &element, primes, span, ctx)?);
        }
        Some(Val { dims, elems })
    }

    /// `x[i]`, `K[i, j]`, `x[i]'`, and a row `K[i]` of a table.
    pub(super) fn index_value(
        &mut self,
        ident: &Ident,
        indices: &[Expr],
        primes: u8,
        span: Span,
        ctx: Ctx,
    ) -> Option<Val> {
        let mut idx = Vec::with_capacity(indices.len());
        let mut ok = true;
        for i in indices {
            match self.int_const(i, "a subscript") {
                Some(v) => idx.push(v),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let binding = self.scope.get(&ident.name).map(|b| b.0);
        let f = match binding {
            Some(Binding::Family(f)) => f,
            Some(Binding::Failed) => return None,
            Some(_) => {
                self.error(
                    ident.span,
                    format!("`{}` is not a family: it cannot be indexed", ident.name),
                    "a scalar",
                )
                .help = Some(format!(
                    "declare a family with ranges, as in `param {}[1..3] = ...`",
                    ident.name
                ));
                return None;
            }
            None => {
                // A printed element name such as `th[3]` (equations print elements so).
                let element = element_name(&ident.name, &idx);
                if let Some(&(b, _)) = self.scope.get(&element) {
                    return self.bound(b, &element, primes, span, ctx).map(Val::scalar);
                }
                return self.name_value(&ident.name, primes, ident.span, ctx);
            }
        };
        let fam = &self.fams[f];
        if idx.len() > fam.dims.len() {
            let n = fam.dims.len();
            let ranges: Vec<String> = fam.dims.iter().map(|&d| range_text(d)).collect();
            let first = fam.span;
            let d = self.error(
                span,
                format!(
                    "`{}` takes {n} {}, but {} {} given",
                    ident.name,
                    if n == 1 { "index" } else { "indices" },
                    idx.len(),
                    if idx.len() == 1 { "was" } else { "were" }
                ),
                "too many indices",
            );
            d.secondary.push(label(
                first,
                format!("declared over [{}]", ranges.join(", ")),
            ));
            return None;
        }
        for (k, (&i, e)) in idx.iter().zip(indices).enumerate() {
            let (lo, hi) = self.fams[f].dims[k];
            if i < lo || i > hi {
                let first = self.fams[f].span;
                let which = if self.fams[f].dims.len() > 1 {
                    format!("index {} of `{}`", k + 1, ident.name)
                } else {
                    format!("`{}`", ident.name)
                };
                let text = self.source.get(e.span.range()).unwrap_or("").to_string();
                let shown = if text == i.to_string() {
                    String::new()
                } else {
                    format!(" (`{text}` is {i})")
                };
                self.error(
                    e.span,
                    format!("index {i} is out of range: {which} runs over {lo}..{hi}"),
                    format!("out of range{shown}"),
                )
                .secondary
                .push(label(first, format!("declared over {lo}..{hi}")));
                return None;
            }
        }
        self.family_value(f, &idx, primes, span, ctx)
    }

    /// `cross(r, v)[3]`: the elements of a call's value at the given subscripts (fewer
    /// subscripts than dimensions give a row, as for a family).
    pub(super) fn element_value(&mut self, base: &Expr, indices: &[Expr], ctx: Ctx) -> Option<Val> {
        let v = self.value(base, ctx)?;
        let mut idx = Vec::with_capacity(indices.len());
        for i in indices {
            idx.push(self.int_const(i, "a subscript")?);
        }
        let text = self.source.get(base.span.range()).unwrap_or("").to_string();
        if idx.len() > v.dims.len() {
            let shape = v.shape_text();
            let n = v.dims.len();
            self.error(
                base.span,
                format!(
                    "`{text}` is {shape}: it takes {n} {}, but {} {} given",
                    if n == 1 { "index" } else { "indices" },
                    idx.len(),
                    if idx.len() == 1 { "was" } else { "were" }
                ),
                format!("this is {shape}"),
            );
            return None;
        }
        let rest: Vec<(i64, i64)> = v.dims[idx.len()..].to_vec();
        let rest_len: usize = rest.iter().map(|&d| range_len(d)).product();
        let mut offset = 0usize;
        for (k, (&i, e)) in idx.iter().zip(indices).enumerate() {
            let (lo, hi) = v.dims[k];
            if i < lo || i > hi {
                self.error(
                    e.span,
                    format!("index {i} is out of range: `{text}` runs over {lo}..{hi}"),
                    "out of range",
                );
                return None;
            }
            offset = offset * range_len((lo, hi)) + usize::try_from(i - lo).unwrap_or(0);
        }
        let start = offset * rest_len;
        Some(Val {
            dims: rest,
            elems: v.elems.get(start..start + rest_len)?.to_vec(),
        })
    }

    /// `[a, b, c]`, `[[..], [..]]`, `[EXPR for i in 1..n]`.
    pub(super) fn vector_literal(&mut self, items: &[Expr], span: Span, ctx: Ctx) -> Option<Val> {
        if items.is_empty() {
            self.error(span, "an empty vector", "no elements");
            return None;
        }
        let mut vals = Vec::new();
        let mut failed = false;
        for item in items {
            if let ExprKind::For { body, loops } = &item.kind {
                let mut out = Vec::new();
                let ok = self.iterate(loops, false, &mut |el| match el.value(body, ctx) {
                    Some(v) => {
                        out.push((v, body.span));
                        true
                    }
                    None => false,
                });
                if !ok {
                    return None;
                }
                vals.extend(out);
                continue;
            }
            match self.value(item, ctx) {
                Some(v) if self.numeric(item, "a vector") => vals.push((v, item.span)),
                _ => failed = true,
            }
        }
        if failed {
            return None;
        }
        let first = vals[0].0.lens();
        for (v, s) in &vals[1..] {
            if v.lens() != first {
                let (vs, fs) = (v.shape_text(), shape_text(&first));
                self.error(
                    *s,
                    format!("the rows of a matrix differ in shape: {vs} and {fs}"),
                    format!("this is {vs}"),
                )
                .secondary
                .push(label(vals[0].1, format!("this is {fs}")));
                return None;
            }
        }
        let mut dims = vec![(1, vals.len() as i64)];
        dims.extend(vals[0].0.dims.iter().map(|&d| (1, range_len(d) as i64)));
        let elems = vals.into_iter().flat_map(|(v, _)| v.elems).collect();
        Some(Val { dims, elems })
    }

    /// Help for a non-scalar where a scalar is needed: how to index it.
    pub(super) fn scalar_help(&self, e: &Expr) -> Option<String> {
        let (ident, given) = match &e.kind {
            ExprKind::Name { ident, .. } => (ident, 0),
            ExprKind::Index { ident, indices } => (ident, indices.len()),
            ExprKind::Deriv { arg, .. } => match &arg.kind {
                ExprKind::Index { ident, indices } => (ident, indices.len()),
                _ => return None,
            },
            _ => {
                return Some(
                    "energies, forces, outputs and function arguments are scalars; take a component `v[1]`, `dot(a, b)` or `norm(v)`".into(),
                )
            }
        };
        let Some(&(Binding::Family(f), _)) = self.scope.get(&ident.name) else {
            return None;
        };
        let fam = &self.fams[f];
        let n = fam.dims.len();
        let ranges: Vec<String> = fam.dims.iter().map(|&d| range_text(d)).collect();
        Some(if given == 0 && n == 1 {
            format!(
                "`{0}` is a family over {1}: write `{0}[i]` for one element, or `sum({0}[i] for i in {1})`",
                ident.name, ranges[0]
            )
        } else {
            format!(
                "`{}` takes {n} indices (over [{}]), but {given} {} given",
                ident.name,
                ranges.join(", "),
                if given == 1 { "was" } else { "were" }
            )
        })
    }
}
