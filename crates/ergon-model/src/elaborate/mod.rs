//! From syntax to a checked [`Model`]: name resolution, typing of conditions, and the
//! language's rules, each broken rule a diagnostic with a span. Families, vectors and
//! matrices are expanded here to scalars (`families`, `builtins`, [`crate::value`]).

mod builtins;
mod events;
mod families;
mod indexing;
mod init;
mod loops;
mod ranges;
mod states;
mod sweeps;

use std::collections::{HashMap, HashSet};

use ergon_sym::{CmpOp, ExprId, Func, Pool, TimeDerivative};
use ergon_syntax::{
    suggest, BinOp, Diagnostic, EnergyKind, Expr, ExprKind, Module, Span, StmtKind, UnaryOp,
};

use crate::value::Val;
use crate::{Coord, Energies, FamilyKind, Input, Model, Output, Param, Setting, SimSpec, State};

/// Options of [`elaborate_with`].
#[derive(Clone, Debug, Default)]
pub struct ElabOptions {
    /// `--set NAME=VALUE` overrides of parameters, applied before families are expanded,
    /// so that a size `n` can change. A name may be a parameter, a family element (`m[2]`)
    /// or a whole parameter family (`m`, every element). Other names are left for
    /// [`Model::values`], which reports the unknown ones.
    pub overrides: Vec<(String, f64)>,
    /// Keep inputs as symbols in the model's expressions instead of their definitions
    /// (for a linearization that differentiates by the inputs).
    pub symbolic_inputs: bool,
}

/// Names that the language gives a meaning of its own.
const RESERVED: &[(&str, &str)] = &[
    ("t", "time"),
    ("pi", "the constant π"),
    ("T", "the kinetic energy"),
    ("V", "the potential energy"),
    ("D", "the dissipation function"),
    ("L", "the Lagrangian"),
    ("P", "the power statement"),
];

const SETTINGS: &[&str] = &[
    "start", "stop", "print", "method", "rtol", "atol", "step", "nmax", "error",
];

#[derive(Clone, Copy, Debug)]
enum Binding {
    Param(usize),
    Coord(usize),
    Let(usize),
    /// A definition whose value had an error: uses of it are not reported again.
    Failed,
    Time,
    Pi,
    /// An indexed family (or a vector or matrix parameter or definition).
    Family(usize),
    /// A loop variable with its current value.
    Index(i64),
    /// An input signal.
    Input(usize),
    /// A first-order state.
    State(usize),
}

/// A family during elaboration.
#[derive(Clone, Debug)]
struct Fam {
    name: String,
    kind: FamilyKind,
    /// Ranges of all dimensions: the declared ones, then those of array-valued elements.
    dims: Vec<(i64, i64)>,
    /// Elements in row-major order; `None` while a `let` family is being defined.
    elems: Vec<Option<Binding>>,
    span: Span,
}

/// What an expression may refer to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    /// Parameter values, initial values, settings: numbers and parameters only.
    Constant,
    /// Energies, forces, definitions.
    Dynamic,
    /// Outputs may also use the energies.
    Output,
}

struct Elaborator<'a> {
    source: &'a str,
    pool: Pool,
    diags: Vec<Diagnostic>,
    scope: HashMap<String, (Binding, Span)>,
    params: Vec<Param>,
    coords: Vec<Coord>,
    /// First-order states; their `rate` is a placeholder until `rates` fills it.
    states: Vec<State>,
    /// The derivative of each state once elaborated (`None` before, or after an error).
    rates: Vec<Option<ExprId>>,
    lets: Vec<(String, ExprId)>,
    /// Lets declared in the file, resolved or not yet: name -> index into `let_order`.
    declared_lets: HashMap<String, Span>,
    /// Coordinates declared in the file (so a parameter value that uses one is told so).
    declared_coords: HashMap<String, Span>,
    /// Inputs declared in the file (so a constant that uses one is told so).
    declared_inputs: HashSet<String>,
    /// A family of coordinates failed to elaborate (so "no coordinates" is not news).
    coord_family_failed: bool,
    /// Definitions whose value is a condition.
    bool_lets: std::collections::HashSet<String>,
    energies: Energies,
    time: ExprId,
    dt: Option<TimeDerivative>,
    /// The symbol-to-derivative pairs `dt` was built from.
    dt_pairs: Vec<(ExprId, ExprId)>,
    fams: Vec<Fam>,
    /// Numeric value of each parameter (NaN when it cannot be computed), for ranges.
    param_values: HashMap<ExprId, f64>,
    /// Parameters whose value fixed a range or an index.
    structural: HashSet<usize>,
    inputs: Vec<Input>,
    opts: ElabOptions,
    /// Loop iterations and family elements so far (see `ranges::spend`).
    expansion: u64,
}

/// Elaborate a parsed module. Returns the model and its warnings, or every error found (with
/// warnings among them).
pub fn elaborate(
    module: &Module,
    source: &str,
) -> Result<(Model, Vec<Diagnostic>), Vec<Diagnostic>> {
    elaborate_with(module, source, &ElabOptions::default())
}

/// [`elaborate`] with options: parameter overrides applied before families are expanded
/// (`ergon run nlink.erg --set n=30`).
pub fn elaborate_with(
    module: &Module,
    source: &str,
    opts: &ElabOptions,
) -> Result<(Model, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut pool = Pool::new();
    let time = pool.symbol("t");
    let mut el = Elaborator {
        source,
        pool,
        diags: Vec::new(),
        scope: HashMap::new(),
        params: Vec::new(),
        coords: Vec::new(),
        states: Vec::new(),
        rates: Vec::new(),
        lets: Vec::new(),
        declared_lets: HashMap::new(),
        declared_coords: HashMap::new(),
        declared_inputs: HashSet::new(),
        coord_family_failed: false,
        bool_lets: Default::default(),
        energies: Energies::default(),
        time,
        dt: None,
        dt_pairs: Vec::new(),
        fams: Vec::new(),
        param_values: HashMap::new(),
        structural: HashSet::new(),
        inputs: Vec::new(),
        opts: opts.clone(),
        expansion: 0,
    };
    el.scope
        .insert("t".into(), (Binding::Time, Span::default()));
    el.scope.insert("pi".into(), (Binding::Pi, Span::default()));
    let model = el.run(module);
    let has_error = el
        .diags
        .iter()
        .any(|d| d.severity == ergon_syntax::Severity::Error);
    match model {
        Some(m) if !has_error => Ok((m, el.diags)),
        _ => Err(el.diags),
    }
}

impl Elaborator<'_> {
    fn error(
        &mut self,
        span: Span,
        message: impl Into<String>,
        label: impl Into<String>,
    ) -> &mut Diagnostic {
        self.diags
            .push(Diagnostic::error(message.into(), span, label.into()));
        self.diags.last_mut().expect("just pushed")
    }

    fn run(&mut self, module: &Module) -> Option<Model> {
        let mut title = None;
        // Pass 1: declarations, in order, so that later statements can use them.
        for stmt in &module.stmts {
            match &stmt.kind {
                StmtKind::Title(text) => {
                    if title.is_some() {
                        self.error(
                            stmt.head_span,
                            "a second `title`",
                            "the title is already given",
                        );
                    }
                    title = Some(text.clone());
                }
                StmtKind::Param(items) => {
                    for item in items {
                        let Some(()) = self.declare(&item.name.name, item.name.span, "parameter")
                        else {
                            continue;
                        };
                        let unit = item.unit.as_ref().map(|(u, _)| u.trim().to_string());
                        let Some(value) = self.value(&item.value, Ctx::Constant) else {
                            self.scope
                                .insert(item.name.name.clone(), (Binding::Failed, item.name.span));
                            continue;
                        };
                        if value.as_scalar().is_none() {
                            // `param p = [1, 2, 3]`: a vector (or matrix) of parameters.
                            self.param_array(&item.name, value, unit);
                            continue;
                        }
                        let idx = self.new_param(
                            &item.name.name,
                            value.elems[0],
                            unit,
                            item.name.span,
                            None,
                        );
                        self.scope.insert(
                            item.name.name.clone(),
                            (Binding::Param(idx), item.name.span),
                        );
                    }
                }
                StmtKind::ParamFamily { head, value, unit } => {
                    self.param_family(head, value, unit.as_ref().map(|u| u.0.trim().to_string()));
                }
                StmtKind::Let { name, .. } => {
                    self.declared_lets
                        .entry(name.name.clone())
                        .or_insert(name.span);
                }
                StmtKind::LetFamily { head, .. } | StmtKind::Input { head, .. } => {
                    if matches!(stmt.kind, StmtKind::Input { .. }) {
                        self.declared_inputs.insert(head.name.name.clone());
                    }
                    self.declared_lets
                        .entry(head.name.name.clone())
                        .or_insert(head.name.span);
                }
                StmtKind::Coord(items) => {
                    for item in items.iter().filter(|i| i.primes == 0) {
                        self.declared_coords
                            .entry(item.name.name.clone())
                            .or_insert(item.name.span);
                    }
                }
                StmtKind::CoordFamily {
                    head, primes: 0, ..
                } => {
                    self.declared_coords
                        .entry(head.name.name.clone())
                        .or_insert(head.name.span);
                }
                _ => {}
            }
        }
        for stmt in &module.stmts {
            match &stmt.kind {
                StmtKind::Coord(items) => self.coords_stmt(items),
                StmtKind::CoordFamily {
                    head,
                    primes,
                    value,
                } => self.coord_family(head, *primes, value.as_ref()),
                StmtKind::State(items) => self.declare_states(items),
                _ => {}
            }
        }
        let coord_pairs: Vec<(ExprId, ExprId)> = self
            .coords
            .iter()
            .flat_map(|c| [(c.q, c.qd), (c.qd, c.qdd)])
            .chain(self.states.iter().map(|s| (s.symbol, s.deriv)))
            .collect();
        self.dt_pairs = coord_pairs.clone();
        self.dt = Some(TimeDerivative::new(self.time, coord_pairs));
        // Pass 2: definitions in order (each may use only earlier ones).
        for stmt in &module.stmts {
            match &stmt.kind {
                StmtKind::Let { name, value } => {
                    if self.declare(&name.name, name.span, "definition").is_none() {
                        continue;
                    }
                    let Some(v) = self.value(value, Ctx::Dynamic) else {
                        self.scope
                            .insert(name.name.clone(), (Binding::Failed, name.span));
                        continue;
                    };
                    let Some(e) = v.as_scalar() else {
                        // `let r = [x, y, z]`: a vector (or matrix) of definitions.
                        self.let_array(name, v);
                        continue;
                    };
                    if self.is_bool(value) {
                        self.bool_lets.insert(name.name.clone());
                    }
                    let idx = self.lets.len();
                    self.lets.push((name.name.clone(), e));
                    self.scope
                        .insert(name.name.clone(), (Binding::Let(idx), name.span));
                }
                StmtKind::LetFamily { head, value } => {
                    self.let_family(head, value, FamilyKind::Let)
                }
                StmtKind::Input { head, value } => self.let_family(head, value, FamilyKind::Input),
                _ => {}
            }
        }
        // Pass 3: energies, forces, settings, outputs.
        let mut forces: Vec<Option<(ExprId, Span)>> = vec![None; self.coords.len()];
        let mut energy_spans: HashMap<&'static str, Span> = HashMap::new();
        let mut sim = SimSpec::default();
        let mut sim_span: Option<Span> = None;
        let mut output_stmts = Vec::new();
        let mut init_stmts = Vec::new();
        let mut events = Vec::new();
        let (mut sweeps, mut response) = (Vec::new(), None);
        for stmt in &module.stmts {
            match &stmt.kind {
                StmtKind::Energy { kind, value } => {
                    let key = energy_name(*kind);
                    if let Some(&first) = energy_spans.get(key) {
                        self.error(
                            stmt.head_span,
                            format!("`{key}` is given twice"),
                            "second statement",
                        )
                        .secondary
                        .push(label(first, "first given here"));
                        continue;
                    }
                    energy_spans.insert(key, stmt.head_span);
                    let Some(e) = self.expr(value, Ctx::Dynamic) else {
                        continue;
                    };
                    if self.is_bool(value) {
                        self.error(
                            value.span,
                            format!("`{key}` must be a number, not a comparison"),
                            "this is a condition",
                        );
                        continue;
                    }
                    let slot = match kind {
                        EnergyKind::T => &mut self.energies.kinetic,
                        EnergyKind::V => &mut self.energies.potential,
                        EnergyKind::D => &mut self.energies.dissipation,
                        EnergyKind::L => &mut self.energies.lagrangian,
                        EnergyKind::P => &mut self.energies.power,
                    };
                    *slot = Some(e);
                }
                StmtKind::Force { coord, value } => {
                    if let Some((Binding::Family(f), _)) = self.scope.get(&coord.name) {
                        let f = *f;
                        if self.fams[f].kind == FamilyKind::Coord {
                            self.error(
                                coord.span,
                                format!("force on the whole family `{}`", coord.name),
                                "a family of coordinates",
                            )
                            .help = Some(format!(
                                "a force acts on one element: `F({0}[i]) = ... for i in {1}`",
                                coord.name,
                                range_text(self.fams[f].dims[0])
                            ));
                            continue;
                        }
                    }
                    let Some(i) = self.coords.iter().position(|c| c.name == coord.name) else {
                        let names: Vec<String> =
                            self.coords.iter().map(|c| c.name.clone()).collect();
                        let hint = suggest(&coord.name, names.iter().map(|s| s.as_str()))
                            .map(|s| format!("did you mean `{s}`?"));
                        let what = match self.scope.get(&coord.name) {
                            Some((Binding::Param(_), _)) => "is a parameter, not a coordinate",
                            Some((Binding::Let(_), _)) => "is a definition, not a coordinate",
                            _ => "is not a coordinate",
                        };
                        let d = self.error(
                            coord.span,
                            format!("force on `{}`, which {what}", coord.name),
                            "not a coordinate",
                        );
                        d.help = Some(hint.unwrap_or_else(|| {
                            format!(
                                "forces act on coordinates: {}",
                                if names.is_empty() {
                                    "none are declared".to_string()
                                } else {
                                    names.join(", ")
                                }
                            )
                        }));
                        continue;
                    };
                    if let Some((_, first)) = forces[i] {
                        self.error(
                            stmt.head_span,
                            format!("a second force on `{}`", coord.name),
                            "second force",
                        )
                        .secondary
                        .push(label(first, "first force here"));
                        continue;
                    }
                    if let Some(e) = self.expr(value, Ctx::Dynamic) {
                        if self.is_bool(value) {
                            self.error(
                                value.span,
                                "a force must be a number, not a comparison",
                                "this is a condition",
                            );
                            continue;
                        }
                        forces[i] = Some((e, stmt.head_span));
                    }
                }
                StmtKind::Sim(settings) => {
                    if let Some(first) = sim_span {
                        self.error(stmt.head_span, "a second `sim` statement", "second")
                            .secondary
                            .push(label(
                                first,
                                "first here; put all settings in one statement",
                            ));
                        continue;
                    }
                    sim_span = Some(stmt.head_span);
                    self.sim_stmt(settings, &mut sim);
                }
                StmtKind::IndexedForce {
                    target,
                    value,
                    loops,
                } => self.indexed_force(stmt.head_span, target, value, loops, &mut forces),
                StmtKind::Output(items) => output_stmts.push(OutputStmt::Items(items)),
                StmtKind::OutputFor(item) => output_stmts.push(OutputStmt::Loop(item)),
                StmtKind::State(items) => self.state_rates(items),
                StmtKind::Init(init) => init_stmts.push((init, stmt.span)),
                StmtKind::When(w) => self.when_stmt(w, stmt.span, &mut events),
                StmtKind::Sweep(s) => self.sweep_stmt(s, stmt.span, &mut sweeps, &mut response),
                _ => {}
            }
        }
        let e = &self.energies;
        if e.lagrangian.is_some() && (e.kinetic.is_some() || e.potential.is_some()) {
            let span = energy_spans["L"];
            self.error(span, "both `L` and `T`/`V` are given", "the Lagrangian")
                .help =
                Some("give either the Lagrangian `L` or the energies `T` and `V`, not both".into());
        }
        let e = &self.energies;
        let given = energy_spans.contains_key("T") || energy_spans.contains_key("L");
        if e.lagrangian.is_none() && e.kinetic.is_none() && !self.coords.is_empty() && !given {
            let span = module.stmts.last().map(|s| s.span).unwrap_or_default();
            self.error(
                span,
                "no kinetic energy `T` or Lagrangian `L` is given",
                "the model ends here",
            )
            .help = Some("add a statement such as `T = 1/2*m*x'^2`".into());
        }
        self.check_state_uses(&forces, &energy_spans);
        if self.coords.is_empty() && self.states.is_empty() && !self.coord_family_failed {
            let span = module
                .stmts
                .first()
                .map(|s| s.head_span)
                .unwrap_or_default();
            self.error(span, "the model has no coordinates", "").help =
                Some("declare one with `coord x = 0, x' = 0`".into());
        }
        let mut outputs: Vec<Output> = Vec::new();
        for stmt in output_stmts {
            match stmt {
                OutputStmt::Items(items) => {
                    for item in items {
                        self.output_item(&item.name, item.name_span, &item.expr, &mut outputs);
                    }
                }
                OutputStmt::Loop(item) => self.output_loop(item, &mut outputs),
            }
        }
        let inits = self.inits(&init_stmts);
        if outputs.is_empty() {
            for c in &self.coords {
                outputs.push(Output {
                    name: c.name.clone(),
                    expr: c.q,
                    span: c.span,
                });
            }
            for c in &self.coords {
                outputs.push(Output {
                    name: format!("{}'", c.name),
                    expr: c.qd,
                    span: c.span,
                });
            }
            for s in &self.states {
                outputs.push(Output {
                    name: s.name.clone(),
                    expr: s.symbol,
                    span: s.span,
                });
            }
        }
        if !self
            .diags
            .iter()
            .any(|d| d.severity == ergon_syntax::Severity::Error)
        {
            let mut init_roots: Vec<ExprId> =
                inits.iter().flat_map(|i| i.residuals.clone()).collect();
            init_roots.extend(events.iter().flat_map(crate::event::Event::roots));
            self.warn_unused_params(&forces, &outputs, &init_roots);
        }
        let families = self.model_families();
        let structural = self.structural_list();
        let zero = self.pool.zero();
        let mut states = std::mem::take(&mut self.states);
        for (s, r) in states.iter_mut().zip(&self.rates) {
            s.rate = r.unwrap_or(zero);
        }
        Some(Model {
            pool: std::mem::take(&mut self.pool),
            title: title.unwrap_or_default(),
            time: self.time,
            params: std::mem::take(&mut self.params),
            coords: std::mem::take(&mut self.coords),
            states,
            lets: std::mem::take(&mut self.lets),
            energies: std::mem::take(&mut self.energies),
            forces: forces.into_iter().map(|f| f.map(|(e, _)| e)).collect(),
            sim,
            outputs,
            energy_spans: energy_spans.into_iter().collect(),
            inputs: std::mem::take(&mut self.inputs),
            families,
            structural,
            symbolic_inputs: self.opts.symbolic_inputs,
            inits,
            events,
            sweeps,
            response,
        })
    }

    /// Check a new name against the reserved ones and earlier declarations.
    fn declare(&mut self, name: &str, span: Span, what: &str) -> Option<()> {
        if let Some((_, meaning)) = RESERVED.iter().find(|(r, _)| *r == name) {
            self.error(
                span,
                format!("`{name}` is reserved for {meaning}"),
                format!("choose another name for this {what}"),
            );
            return None;
        }
        if Func::from_name(name).is_some() {
            self.error(
                span,
                format!("`{name}` is the name of a function"),
                format!("choose another name for this {what}"),
            );
            return None;
        }
        if let Some(&(_, first)) = self.scope.get(name) {
            self.error(
                span,
                format!("`{name}` is already defined"),
                "second definition",
            )
            .secondary
            .push(label(first, "first defined here"));
            return None;
        }
        Some(())
    }

    fn coords_stmt(&mut self, items: &[ergon_syntax::CoordItem]) {
        for item in items {
            let name = &item.name.name;
            if item.primes == 0 {
                if self.declare(name, item.name.span, "coordinate").is_none() {
                    continue;
                }
                let q = self.pool.symbol(name);
                let qd = self.pool.symbol(&format!("{name}'"));
                let qdd = self.pool.symbol(&format!("{name}''"));
                let init = item
                    .value
                    .as_ref()
                    .and_then(|v| self.expr(v, Ctx::Constant));
                let idx = self.coords.len();
                self.coords.push(Coord {
                    name: name.clone(),
                    q,
                    qd,
                    qdd,
                    init_pos: init,
                    init_vel: None,
                    span: item.name.span,
                });
                self.scope
                    .insert(name.clone(), (Binding::Coord(idx), item.name.span));
            } else if item.primes == 1 {
                if self.family_velocity(&item.name, item.value.as_ref()) {
                    continue;
                }
                let Some(idx) = self.coords.iter().position(|c| &c.name == name) else {
                    self.error(
                        item.name.span,
                        format!("initial velocity of `{name}` before `{name}` is declared"),
                        "not a coordinate yet",
                    )
                    .help = Some(format!(
                        "write the position first: `coord {name} = 0, {name}' = ...`"
                    ));
                    continue;
                };
                if self.coords[idx].init_vel.is_some() {
                    self.error(
                        item.name.span,
                        format!("a second initial velocity for `{name}`"),
                        "given twice",
                    );
                    continue;
                }
                let v = item
                    .value
                    .as_ref()
                    .and_then(|v| self.expr(v, Ctx::Constant));
                self.coords[idx].init_vel = v;
            } else {
                self.error(
                    item.name.span,
                    "only a position and a velocity can be given initial values",
                    "an acceleration is computed, not given",
                );
            }
        }
    }

    fn sim_stmt(&mut self, settings: &[ergon_syntax::Setting], sim: &mut SimSpec) {
        for s in settings {
            let key = s.key.name.as_str();
            if key == "method" {
                match &s.value.kind {
                    ExprKind::Name { ident, primes: 0 } => {
                        sim.method = Some((ident.name.clone(), s.value.span))
                    }
                    _ => {
                        self.error(
                            s.value.span,
                            "`method` must be a method name",
                            "expected a name such as `dopri5`",
                        );
                    }
                }
                continue;
            }
            if key == "error" {
                match &s.value.kind {
                    ExprKind::Name { ident, primes: 0 }
                        if ["mixed", "rel", "abs"].contains(&ident.name.as_str()) =>
                    {
                        sim.error = Some((ident.name.clone(), s.value.span))
                    }
                    _ => {
                        self.error(s.value.span, "`error` must be `mixed`, `rel` or `abs`", "not an error measure")
                            .help = Some("`mixed` is atol + rtol*|y|; `rel` and `abs` are the 1973 decks' REL and ABS".into());
                    }
                }
                continue;
            }
            let slot = match key {
                "start" => &mut sim.start,
                "stop" => &mut sim.stop,
                "print" => &mut sim.print,
                "rtol" => &mut sim.rtol,
                "atol" => &mut sim.atol,
                "step" => &mut sim.step,
                "nmax" => &mut sim.nmax,
                _ => {
                    let hint = suggest(key, SETTINGS.iter().copied());
                    let d = self.error(
                        s.key.span,
                        format!("unknown setting `{key}`"),
                        "not a simulation setting",
                    );
                    d.help = Some(match hint {
                        Some(h) => format!("did you mean `{h}`?"),
                        None => format!("the settings are: {}", SETTINGS.join(", ")),
                    });
                    continue;
                }
            };
            if slot.is_some() {
                let d = Diagnostic::error(
                    format!("setting `{key}` is given twice"),
                    s.key.span,
                    "second time".to_string(),
                );
                self.diags.push(d);
                continue;
            }
            // Evaluate later (with the parameter values of the run), but type-check now.
            let span = s.value.span;
            if let Some(v) = self.expr(&s.value, Ctx::Constant) {
                *slot = Some(Setting { value: v, span });
            }
        }
    }

    /// Whether an expression is a condition rather than a number. Decided on the syntax,
    /// because the pool folds constant comparisons to the numbers 0 and 1.
    fn is_bool(&self, e: &Expr) -> bool {
        match &e.kind {
            ExprKind::Binary { op, .. } => {
                op.is_comparison() || matches!(op, BinOp::And | BinOp::Or)
            }
            ExprKind::Unary {
                op: UnaryOp::Not, ..
            } => true,
            ExprKind::Name { ident, primes: 0 } => self.bool_lets.contains(&ident.name),
            _ => false,
        }
    }

    /// `init_roots`: the residuals of the `init` statements, which use parameters too.
    fn warn_unused_params(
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
        let mut used = std::collections::HashSet::new();
        for r in roots {
            used.extend(self.pool.free_symbols(r));
        }
        for &i in &self.structural {
            used.insert(self.params[i].symbol);
        }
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

    /// Lower a syntax expression that must be a scalar into the pool, reporting problems.
    /// `None` after an error.
    fn expr(&mut self, e: &Expr, ctx: Ctx) -> Option<ExprId> {
        let v = self.value(e, ctx)?;
        self.scalar(v, e)
    }

    /// The scalar of `v`, or a diagnostic naming the shape that `e` has instead.
    fn scalar(&mut self, v: Val, e: &Expr) -> Option<ExprId> {
        if let Some(s) = v.as_scalar() {
            return Some(s);
        }
        let shape = v.shape_text();
        let help = self.scalar_help(e);
        let d = self.error(
            e.span,
            format!("{shape} where a scalar is expected"),
            format!("this is {shape}"),
        );
        d.help = help;
        None
    }

    /// Lower a syntax expression of any shape into the pool. `None` after an error.
    fn value(&mut self, e: &Expr, ctx: Ctx) -> Option<Val> {
        let scalar = |x: Option<ExprId>| x.map(Val::scalar);
        match &e.kind {
            ExprKind::Number { value, text } => Some(Val::scalar(self.number(*value, text))),
            ExprKind::Name { ident, primes } => self.name_value(&ident.name, *primes, e.span, ctx),
            ExprKind::Unary { op, arg } => {
                let a = self.value(arg, ctx)?;
                match op {
                    UnaryOp::Neg => self
                        .numeric(arg, "`-`")
                        .then(|| a.map(|x| self.pool.neg(x))),
                    UnaryOp::Plus => self.numeric(arg, "`+`").then_some(a),
                    UnaryOp::Not => {
                        let a = self.scalar(a, arg)?;
                        scalar(self.boolean(arg, "`not`").then(|| self.pool.not(a)))
                    }
                }
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let a = self.value(lhs, ctx);
                let b = self.value(rhs, ctx);
                let (a, b) = (a?, b?);
                if a.as_scalar().is_none() || b.as_scalar().is_none() {
                    return self.array_binary(*op, a, lhs, b, rhs, e.span);
                }
                scalar(self.binary(*op, a.elems[0], lhs, b.elems[0], rhs))
            }
            ExprKind::Call { func, args } => {
                if let Some(v) = self.builtin(&func.name, func.span, args, e.span, ctx) {
                    return v;
                }
                scalar(self.call(&func.name, func.span, args, e.span, ctx))
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                let c = self.expr(cond, ctx)?;
                if !self.boolean(cond, "`if`") {
                    return None;
                }
                // A condition that folds to a constant (on loop variables, say) chooses its
                // branch now, so that `if i == 1 then 0 else x[i-1]` never reads `x[0]`.
                if let Some(n) = self.pool.as_number(c) {
                    let branch = if n.is_zero() { otherwise } else { then };
                    let v = self.value(branch, ctx)?;
                    return self.numeric(branch, "`if`").then_some(v);
                }
                let a = self.value(then, ctx);
                let b = self.value(otherwise, ctx);
                let (a, b) = (a?, b?);
                let ok = self.numeric(then, "`then`") & self.numeric(otherwise, "`else`");
                if !ok {
                    return None;
                }
                if a.lens() != b.lens() {
                    self.error(
                        otherwise.span,
                        format!(
                            "the branches of `if` differ in shape: {} and {}",
                            a.shape_text(),
                            b.shape_text()
                        ),
                        format!("this is {}", b.shape_text()),
                    )
                    .secondary
                    .push(label(then.span, format!("this is {}", a.shape_text())));
                    return None;
                }
                let elems = a
                    .elems
                    .iter()
                    .zip(&b.elems)
                    .map(|(&x, &y)| self.pool.ite(c, x, y))
                    .collect();
                Some(Val {
                    dims: a.dims,
                    elems,
                })
            }
            ExprKind::Index { ident, indices } => self.index_value(ident, indices, 0, e.span, ctx),
            ExprKind::Deriv { arg, primes } => match &arg.kind {
                ExprKind::Index { ident, indices } => {
                    self.index_value(ident, indices, *primes, e.span, ctx)
                }
                _ => {
                    self.error(
                        e.span,
                        "a time derivative `'` can only follow a name",
                        "this `'` follows an expression",
                    );
                    None
                }
            },
            ExprKind::Vector(items) => self.vector_literal(items, e.span, ctx),
            ExprKind::For { .. } => {
                self.error(
                    e.span,
                    "a `for` comprehension outside `sum(...)`, `prod(...)` or `[...]`",
                    "nothing collects these values",
                )
                .help = Some(
                    "write `sum(EXPR for i in 1..n)`, `prod(...)`, or `[EXPR for i in 1..n]` for a vector".into(),
                );
                None
            }
            ExprKind::Str(_) => {
                self.error(e.span, "a string where a number is expected", "a string")
                    .help =
                    Some("strings are used only as the sequence of `rot(\"zyx\", a, b, c)`".into());
                None
            }
        }
    }

    fn number(&mut self, value: f64, text: &str) -> ExprId {
        // Integers as written stay exact, so that 1/2 is a rational.
        if !text.contains(['.', 'e', 'E']) {
            if let Ok(n) = text.parse::<i64>() {
                return self.pool.int(n);
            }
        }
        self.pool.num(value)
    }

    /// Report a condition where a number is needed; true when `e` is a number.
    fn numeric(&mut self, e: &Expr, what: &str) -> bool {
        if self.is_bool(e) {
            self.error(
                e.span,
                format!("a comparison used as a number in {what}"),
                "this is a condition",
            )
            .help = Some("use `if COND then A else B` to choose between numbers".into());
            return false;
        }
        true
    }

    /// Report a number where a condition is needed; true when `e` is a condition.
    fn boolean(&mut self, e: &Expr, what: &str) -> bool {
        if !self.is_bool(e) {
            let d = if what == "`if`" {
                self.error(
                    e.span,
                    "the condition of `if` must be a comparison",
                    "this is a number",
                )
            } else {
                self.error(
                    e.span,
                    format!("the operands of {what} must be comparisons"),
                    "this is a number",
                )
            };
            d.help = Some("write a comparison such as `x > 0`".into());
            return false;
        }
        true
    }

    fn binary(
        &mut self,
        op: BinOp,
        a: ExprId,
        lhs: &Expr,
        b: ExprId,
        rhs: &Expr,
    ) -> Option<ExprId> {
        let sym = binop_text(op);
        let sb = rhs.span;
        match op {
            BinOp::And | BinOp::Or => {
                let ok = self.boolean(lhs, sym) & self.boolean(rhs, sym);
                ok.then(|| {
                    if op == BinOp::And {
                        self.pool.and(a, b)
                    } else {
                        self.pool.or(a, b)
                    }
                })
            }
            _ => {
                if !(self.numeric(lhs, sym) & self.numeric(rhs, sym)) {
                    return None;
                }
                let p = &mut self.pool;
                Some(match op {
                    BinOp::Add => p.add(a, b),
                    BinOp::Sub => p.sub(a, b),
                    BinOp::Mul => p.mul(a, b),
                    BinOp::Div => {
                        if p.as_number(b).is_some_and(|n| n.is_zero()) {
                            self.error(sb, "division by zero", "this is zero");
                            return None;
                        }
                        p.div(a, b)
                    }
                    BinOp::Pow => p.pow(a, b),
                    BinOp::Lt => p.cmp(CmpOp::Lt, a, b),
                    BinOp::Le => p.cmp(CmpOp::Le, a, b),
                    BinOp::Gt => p.cmp(CmpOp::Gt, a, b),
                    BinOp::Ge => p.cmp(CmpOp::Ge, a, b),
                    BinOp::Eq => p.cmp(CmpOp::Eq, a, b),
                    BinOp::Ne => p.cmp(CmpOp::Ne, a, b),
                    BinOp::And | BinOp::Or => unreachable!("handled above"),
                })
            }
        }
    }

    fn call(
        &mut self,
        name: &str,
        name_span: Span,
        args: &[Expr],
        span: Span,
        ctx: Ctx,
    ) -> Option<ExprId> {
        let Some(f) = Func::from_name(name) else {
            let candidates = FUNCTIONS.iter().copied();
            let d = self.error(
                name_span,
                format!("unknown function `{name}`"),
                "not a function",
            );
            d.help = Some(match suggest(name, candidates) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("the functions are: {}", FUNCTIONS.join(", ")),
            });
            return None;
        };
        let ok = match f.arity() {
            Some(n) => args.len() == n,
            None => !args.is_empty(),
        };
        if !ok {
            let want = match f.arity() {
                Some(1) => "1 argument".to_string(),
                Some(n) => format!("{n} arguments"),
                None => "at least 1 argument".to_string(),
            };
            self.error(
                span,
                format!(
                    "`{name}` takes {want}, but {} {} given",
                    args.len(),
                    if args.len() == 1 { "was" } else { "were" }
                ),
                format!("expected {want}"),
            );
            return None;
        }
        let mut lowered = Vec::with_capacity(args.len());
        let mut failed = false;
        for a in args {
            match self.expr(a, ctx) {
                Some(e) if self.numeric(a, &format!("`{name}`")) => lowered.push(e),
                _ => failed = true,
            }
        }
        if failed {
            return None;
        }
        match self.pool.func(f, &lowered) {
            Ok(e) => Some(e),
            Err(err) => {
                self.error(span, err.to_string(), "here");
                None
            }
        }
    }

    fn name_value(&mut self, name: &str, primes: u8, span: Span, ctx: Ctx) -> Option<Val> {
        if let Some(e) = self.energy_ref(name, span, ctx) {
            let e = e?;
            return self.time_derivative(e, primes, name, span).map(Val::scalar);
        }
        let Some(&(binding, _)) = self.scope.get(name) else {
            if ctx == Ctx::Constant && self.declared_coords.contains_key(name) {
                self.error(
                    span,
                    format!("`{name}` is a coordinate, but a constant is needed here"),
                    "not a constant",
                )
                .help = Some("parameter values may use only numbers and earlier parameters".into());
                return None;
            }
            if ctx == Ctx::Constant && self.declared_lets.contains_key(name) {
                let what = if self.declared_inputs.contains(name) {
                    "an input"
                } else {
                    "a definition"
                };
                self.error(
                    span,
                    format!("`{name}` is {what}, but a constant is needed here"),
                    "not a constant",
                )
                .help = Some("initial values, parameter values and settings may use only numbers and parameters".into());
                return None;
            }
            if let Some(def) = self.declared_lets.get(name).copied() {
                let (line, _) = ergon_syntax::line_col(self.source, def.start);
                self.error(
                    span,
                    format!("`{name}` is used before its definition"),
                    "not defined yet",
                )
                .secondary
                .push(label(def, format!("defined later, on line {line}")));
                return None;
            }
            let candidates: Vec<String> = self.scope.keys().cloned().collect();
            let hint = suggest(name, candidates.iter().map(|s| s.as_str())).map(|s| s.to_string());
            let d = self.error(span, format!("unknown name `{name}`"), "not defined");
            d.help = Some(match hint {
                Some(s) => format!("did you mean `{s}`?"),
                None if ctx == Ctx::Constant => format!("declare it with `param {name} = VALUE`"),
                None => format!("declare it with `param {name} = VALUE`, `coord {name} = VALUE` or `let {name} = EXPR`"),
            });
            return None;
        };
        if let Binding::Family(f) = binding {
            return self.family_value(f, &[], primes, span, ctx);
        }
        self.bound(binding, name, primes, span, ctx)
            .map(Val::scalar)
    }

    /// The value of a scalar binding with `primes` time derivatives.
    fn bound(
        &mut self,
        binding: Binding,
        name: &str,
        primes: u8,
        span: Span,
        ctx: Ctx,
    ) -> Option<ExprId> {
        if ctx == Ctx::Constant {
            let what = match binding {
                Binding::Coord(_) => Some("a coordinate"),
                Binding::State(_) => Some("a state"),
                Binding::Let(_) => Some("a definition"),
                Binding::Input(_) => Some("an input"),
                Binding::Time => Some("time"),
                _ => None,
            };
            if let Some(what) = what {
                self.error(span, format!("`{name}` is {what}, but a constant is needed here"), "not a constant")
                    .help = Some("initial values, parameter values and settings may use only numbers and parameters".into());
                return None;
            }
        }
        let base = match binding {
            Binding::Param(i) => {
                if primes > 0 {
                    self.error(
                        span,
                        format!("`{name}` is a parameter: it has no time derivative"),
                        "a constant",
                    );
                    return None;
                }
                return Some(self.params[i].symbol);
            }
            Binding::Pi => {
                if primes > 0 {
                    self.error(
                        span,
                        "`pi` is a constant: it has no time derivative",
                        "a constant",
                    );
                    return None;
                }
                return Some(self.pool.num(std::f64::consts::PI));
            }
            Binding::Time => {
                if primes > 0 {
                    self.error(span, "the time derivative of `t` is 1; write 1", "here");
                    return None;
                }
                return Some(self.time);
            }
            Binding::Coord(i) => {
                let c = &self.coords[i];
                return match primes {
                    0 => Some(c.q),
                    1 => Some(c.qd),
                    2 => Some(c.qdd),
                    _ => {
                        self.error(span, format!("`{name}` with {primes} primes: only `{name}'` and `{name}''` exist"), "too many primes");
                        None
                    }
                };
            }
            Binding::State(i) => {
                let s = &self.states[i];
                return match primes {
                    0 => Some(s.symbol),
                    1 => Some(s.deriv),
                    _ => {
                        self.error(
                            span,
                            format!(
                                "`{name}` is a state: it has only a first derivative `{name}'`"
                            ),
                            "too many primes",
                        );
                        None
                    }
                };
            }
            Binding::Let(i) => self.lets[i].1,
            Binding::Input(i) => {
                let input = &self.inputs[i];
                if self.opts.symbolic_inputs && primes == 0 {
                    return Some(input.symbol);
                }
                input.value
            }
            Binding::Index(v) => {
                if primes > 0 {
                    self.error(
                        span,
                        format!("`{name}` is a loop variable: it has no time derivative"),
                        "an integer",
                    );
                    return None;
                }
                return Some(self.pool.int(v));
            }
            Binding::Family(_) => {
                self.error(span, format!("`{name}` is a family"), "needs an index");
                return None;
            }
            Binding::Failed => return None,
        };
        self.time_derivative(base, primes, name, span)
    }

    /// `T`, `V`, `D`, `L`, `P` in an expression: `None` if `name` is not an energy name;
    /// `Some(None)` after an error.
    fn energy_ref(&mut self, name: &str, span: Span, ctx: Ctx) -> Option<Option<ExprId>> {
        if !matches!(name, "T" | "V" | "D" | "L" | "P") {
            return None;
        }
        if ctx != Ctx::Output {
            self.error(
                span,
                format!("`{name}` may be used only in the output list"),
                "an energy",
            )
            .help = Some(
                "energies are defined by their own statements; use a `let` to share terms".into(),
            );
            return Some(None);
        }
        let e = &self.energies;
        let found = match name {
            "T" => e.kinetic,
            "V" => e.potential,
            "D" => e.dissipation,
            "P" => e.power,
            _ => e.lagrangian.or_else(|| {
                e.kinetic.map(|t| match e.potential {
                    Some(v) => self.pool.sub(t, v),
                    None => t,
                })
            }),
        };
        if found.is_none() {
            self.error(
                span,
                format!("`{name}` is used but no `{name} = ...` statement gives it"),
                "not given",
            );
        }
        Some(found)
    }

    fn time_derivative(
        &mut self,
        mut e: ExprId,
        primes: u8,
        name: &str,
        span: Span,
    ) -> Option<ExprId> {
        if primes > 2 {
            self.error(
                span,
                format!("`{name}` with {primes} primes: at most two are allowed"),
                "too many primes",
            );
            return None;
        }
        for k in 0..primes {
            if k > 0 {
                if let Some(s) = self.state_derivative_in(e) {
                    self.error(
                        span,
                        format!("`{name}` with {primes} primes would need the derivative of `{s}'`"),
                        "a second derivative through a state",
                    )
                    .help = Some("states have only a first derivative; name the expression with a `let` and write it out".into());
                    return None;
                }
            }
            let dt = self
                .dt
                .as_mut()
                .expect("time derivative is set before definitions");
            e = dt.apply(&mut self.pool, e);
        }
        Some(e)
    }
}

impl Elaborator<'_> {
    /// Teach the time derivative that `symbol` moves as `value` does.
    fn add_time_derivative(&mut self, symbol: ExprId, value: ExprId) {
        let Some(dt) = self.dt.as_mut() else {
            return;
        };
        let d = dt.apply(&mut self.pool, value);
        self.dt_pairs.push((symbol, d));
        self.dt = Some(TimeDerivative::new(self.time, self.dt_pairs.clone()));
    }
}

fn label(span: Span, message: impl Into<String>) -> ergon_syntax::Label {
    ergon_syntax::Label {
        span,
        message: message.into(),
    }
}

fn energy_name(k: EnergyKind) -> &'static str {
    match k {
        EnergyKind::T => "T",
        EnergyKind::V => "V",
        EnergyKind::D => "D",
        EnergyKind::L => "L",
        EnergyKind::P => "P",
    }
}

fn binop_text(op: BinOp) -> &'static str {
    match op {
        BinOp::Add => "`+`",
        BinOp::Sub => "`-`",
        BinOp::Mul => "`*`",
        BinOp::Div => "`/`",
        BinOp::Pow => "`^`",
        BinOp::Lt => "`<`",
        BinOp::Le => "`<=`",
        BinOp::Gt => "`>`",
        BinOp::Ge => "`>=`",
        BinOp::Eq => "`==`",
        BinOp::Ne => "`!=`",
        BinOp::And => "`and`",
        BinOp::Or => "`or`",
    }
}

const FUNCTIONS: &[&str] = &[
    "sin",
    "cos",
    "tan",
    "exp",
    "log",
    "sqrt",
    "atan",
    "atan2",
    "tanh",
    "abs",
    "sign",
    "aint",
    "min",
    "max",
    "sum",
    "prod",
    "dot",
    "cross",
    "norm",
    "transpose",
    "skew",
    "rot_x",
    "rot_y",
    "rot_z",
    "rot",
    "step",
    "ramp",
    "pulse",
    "interp",
];

/// An `output` statement, or one looped item of it.
enum OutputStmt<'m> {
    Items(&'m [ergon_syntax::OutputItem]),
    Loop(&'m ergon_syntax::OutputLoop),
}

/// `a..b` for messages.
fn range_text(r: (i64, i64)) -> String {
    format!("{}..{}", r.0, r.1)
}

/// Column names `base[i,j]` for every element of `v` (`base` alone for a scalar). A name
/// that already has subscripts (`p[2]`) gets the element's appended: `p[2,1]`.
fn array_names(base: &str, v: &Val) -> Vec<String> {
    if v.dims.is_empty() {
        return vec![base.to_string()];
    }
    ranges::index_tuples(&v.dims)
        .into_iter()
        .map(|idx| match base.strip_suffix(']') {
            Some(open) => {
                let parts: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
                format!("{open},{}]", parts.join(","))
            }
            None => ranges::element_name(base, &idx),
        })
        .collect()
}

impl Model {
    /// Elaborate one expression in the model's scope (parameters, coordinates and their
    /// derivatives, definitions, energies, `t`), into the model's pool. Used for expressions
    /// given after the model, such as output expressions on the command line; printing an
    /// expression and parsing it back with this gives the same `ExprId`.
    pub fn parse_expr(&mut self, text: &str) -> Result<ExprId, Vec<Diagnostic>> {
        let expr = ergon_syntax::parse_expr(text)?;
        let mut scope = HashMap::new();
        scope.insert("t".to_string(), (Binding::Time, Span::default()));
        scope.insert("pi".to_string(), (Binding::Pi, Span::default()));
        for (i, p) in self.params.iter().enumerate() {
            scope.insert(p.name.clone(), (Binding::Param(i), p.span));
        }
        for (i, c) in self.coords.iter().enumerate() {
            scope.insert(c.name.clone(), (Binding::Coord(i), c.span));
        }
        for (i, (name, _)) in self.lets.iter().enumerate() {
            scope.insert(name.clone(), (Binding::Let(i), Span::default()));
        }
        for (i, input) in self.inputs.iter().enumerate() {
            scope.insert(input.name.clone(), (Binding::Input(i), input.span));
        }
        for (i, s) in self.states.iter().enumerate() {
            scope.insert(s.name.clone(), (Binding::State(i), s.span));
        }
        let pairs: Vec<(ExprId, ExprId)> = self
            .coords
            .iter()
            .flat_map(|c| [(c.q, c.qd), (c.qd, c.qdd)])
            .chain(self.states.iter().map(|s| (s.symbol, s.deriv)))
            .collect();
        let mut el = Elaborator {
            source: text,
            pool: std::mem::take(&mut self.pool),
            diags: Vec::new(),
            scope,
            params: self.params.clone(),
            coords: self.coords.clone(),
            states: self.states.clone(),
            rates: self.states.iter().map(|s| Some(s.rate)).collect(),
            lets: self.lets.clone(),
            declared_lets: HashMap::new(),
            declared_coords: HashMap::new(),
            declared_inputs: HashSet::new(),
            coord_family_failed: false,
            bool_lets: Default::default(),
            energies: self.energies.clone(),
            time: self.time,
            dt: Some(TimeDerivative::new(self.time, pairs.clone())),
            dt_pairs: pairs,
            fams: Vec::new(),
            param_values: HashMap::new(),
            structural: HashSet::new(),
            inputs: self.inputs.clone(),
            opts: ElabOptions::default(),
            expansion: 0,
        };
        let result = el.expr(&expr, Ctx::Output);
        self.pool = std::mem::take(&mut el.pool);
        match result {
            Some(e) if el.diags.is_empty() => Ok(e),
            _ => Err(el.diags),
        }
    }
}
