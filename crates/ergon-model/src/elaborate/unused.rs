//! The warning for parameters that nothing uses.

use super::*;

impl Elaborator<'_> {
    /// `init_roots`: the residuals of the `init` statements, which use parameters too.
    pub(super) fn warn_unused_params(
        &mut self,
        forces: &[Option<(ExprId, Span)>],
        outputs: &[Output],
        init_roots: &[ExprId],
    ) {
        let mut roots: Vec<ExprId> = Vec::new();
        let e = &self.energies;
        roots.extend(
            [e.kinetic, e.potential, e.dissipation, e.lagrangian, e.power]
                .into_iter()
                .flatten(),
        );
        roots.extend(forces.iter().flatten().map(|(e, _)| *e));
        roots.extend(outputs.iter().map(|o| o.expr));
        roots.extend_from_slice(init_roots);
        roots.extend(self.params.iter().map(|p| p.value));
        roots.extend(
            self.coords
                .iter()
                .flat_map(|c| [c.init_pos, c.init_vel])
                .flatten(),
        );
        roots.extend(self.inputs.iter().map(|i| i.value));
        roots.extend(self.states.iter().filter_map(|s| s.init));
        roots.extend(self.rates.iter().flatten());
        let mut used: HashSet<ExprId> = self.pool.free_symbols_of(&roots).into_iter().collect();
        for &i in &self.structural {
            used.insert(self.params[i].symbol);
        }
        for p in &self.params {
            let base = p.name.split('[').next().unwrap_or(&p.name);
            if self.dropped_names.contains(base) {
                used.insert(p.symbol);
            }
        }
        // A `let` named in the branch of an option that is off brings its own parameters
        // (its value has every `let` it reads already substituted).
        let dropped_lets: Vec<ExprId> = self
            .lets
            .iter()
            .filter(|(name, _)| {
                let base = name.split('[').next().unwrap_or(name);
                self.dropped_names.contains(base)
            })
            .map(|(_, e)| *e)
            .collect();
        used.extend(self.pool.free_symbols_of(&dropped_lets));
        // A family is reported once, and only when none of its elements is used (a table
        // need not be used in full).
        let mut in_family: HashMap<usize, usize> = HashMap::new();
        for (f, fam) in self.fams.iter().enumerate() {
            for b in fam.elems.iter().flatten() {
                match (fam.kind, b) {
                    (FamilyKind::Param, Binding::Param(i))
                    | (FamilyKind::Coord, Binding::Coord(i)) => {
                        in_family.insert(*i, f);
                    }
                    _ => {}
                }
            }
        }
        let mut unused: Vec<(String, Span)> = Vec::new();
        let mut family_used: HashMap<usize, bool> = HashMap::new();
        for (i, p) in self.params.iter().enumerate() {
            match in_family.get(&i) {
                Some(&f) if self.fams[f].kind == FamilyKind::Param => {
                    *family_used.entry(f).or_default() |= used.contains(&p.symbol);
                }
                _ => {
                    if !used.contains(&p.symbol) {
                        unused.push((p.name.clone(), p.span));
                    }
                }
            }
        }
        let mut fams: Vec<(usize, bool)> = family_used.into_iter().collect();
        fams.sort_unstable();
        for (f, u) in fams {
            if !u {
                unused.push((self.fams[f].name.clone(), self.fams[f].span));
            }
        }
        for (name, span) in unused {
            self.diags.push(Diagnostic::warning(
                format!("parameter `{name}` is never used"),
                span,
                "declared here".to_string(),
            ));
        }
        let mut missing: Vec<(String, Span)> = Vec::new();
        let mut reported = std::collections::HashSet::new();
        for (i, c) in self.coords.iter().enumerate() {
            if c.init_pos.is_some() {
                continue;
            }
            match in_family.get(&i) {
                Some(&f) if self.fams[f].kind == FamilyKind::Coord => {
                    if reported.insert(f) {
                        missing.push((self.fams[f].name.clone(), self.fams[f].span));
                    }
                }
                _ => missing.push((c.name.clone(), c.span)),
            }
        }
        for (name, span) in missing {
            self.diags.push(
                Diagnostic::warning(
                    format!("coordinate `{name}` has no initial value; it starts at 0"),
                    span,
                    "no initial value".to_string(),
                )
                .with_help(match self.fams.iter().find(|f| f.name == name) {
                    Some(f) => format!(
                        "give them with `coord {name}[{}] = VALUE`",
                        f.dims
                            .iter()
                            .map(|&d| range_text(d))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    None => format!("give one with `coord {name} = VALUE`"),
                }),
            );
        }
    }
}
