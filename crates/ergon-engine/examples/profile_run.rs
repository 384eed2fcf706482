//! Where the time of one run goes: phase times and call counts for any model.
//!
//! ```sh
//! cargo run --release --example profile_run -p ergon-engine -- models/ddts/active_table.erg \
//!     --stop 1 [--trace] [--repeats 5]
//! ```
//!
//! Prints (to stdout) the time of load, compile, `prepare` (initialization) and the
//! integration (median of `--repeats`), the solver statistics, how often the integrator called
//! each part of the system (right-hand sides, guards, mode updates, Jacobians), the number of
//! compiled-program runs behind them, and the tape's instruction histogram by opcode.
//! `--trace` adds one line per call (time and kind), for finding where evaluations cluster.

use std::collections::BTreeMap;
use std::time::Instant;

use ergon_engine::{Backend, MechSystem, RunOptions};
use ergon_solve::{integrate, Flow, OdeSystem, SystemError};
use ergon_tape::{Inst, Program};

/// Counts every call the integrator makes into the system.
struct Counting<'a> {
    inner: &'a mut MechSystem,
    rhs: u64,
    guards: u64,
    modes: u64,
    switches: u64,
    jacobians: u64,
    trace: bool,
}

impl Counting<'_> {
    fn log(&self, what: &str, t: f64) {
        if self.trace {
            println!("trace {what} {t:.9e}");
        }
    }
}

impl OdeSystem for Counting<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        self.rhs += 1;
        self.log("rhs", t);
        self.inner.rhs(t, y, dy)
    }
    fn n_guards(&self) -> usize {
        self.inner.n_guards()
    }
    fn guards(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), SystemError> {
        self.guards += 1;
        self.log("guards", t);
        self.inner.guards(t, y, g)
    }
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut [f64]) -> Result<bool, SystemError> {
        self.jacobians += 1;
        self.inner.jacobian(t, y, jac)
    }
    fn time_derivative(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<bool, SystemError> {
        self.inner.time_derivative(t, y, d)
    }
    fn update_modes(&mut self, t: f64, y: &[f64]) -> Result<(), SystemError> {
        self.modes += 1;
        self.log("update_modes", t);
        self.inner.update_modes(t, y)
    }
    fn after_switch(&mut self, t: f64, y: &mut [f64]) -> Result<Flow, SystemError> {
        self.switches += 1;
        self.log("after_switch", t);
        self.inner.after_switch(t, y)
    }
}

fn histogram(p: &Program) -> String {
    let mut h: BTreeMap<String, usize> = BTreeMap::new();
    for inst in &p.insts {
        let name = match inst {
            Inst::Unary(f, _) => format!("{f:?}"),
            Inst::Cmp(..) => "Cmp".to_string(),
            other => format!("{other:?}")
                .split('(')
                .next()
                .unwrap_or("?")
                .to_string(),
        };
        *h.entry(name).or_default() += 1;
    }
    let mut v: Vec<(String, usize)> = h.into_iter().collect();
    v.sort_by_key(|e| std::cmp::Reverse(e.1));
    let mut denominators: Vec<u32> = p
        .insts
        .iter()
        .filter_map(|i| match i {
            Inst::Div(_, d) => Some(*d),
            _ => None,
        })
        .collect();
    denominators.sort_unstable();
    denominators.dedup();
    let one_over = p
        .insts
        .iter()
        .filter(|i| matches!(i, Inst::Div(a, _) if matches!(p.insts[*a as usize], Inst::Const(c) if c == 1.0)))
        .count();
    let trig_sums = p
        .insts
        .iter()
        .filter(|i| {
            matches!(i, Inst::Unary(ergon_tape::UnaryFn::Sin | ergon_tape::UnaryFn::Cos, a)
                if matches!(p.insts[*a as usize], Inst::Add(..) | Inst::Sub(..)))
        })
        .count();
    let list = v
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "{list}; {} distinct denominators, {one_over} reciprocals, {trig_sums} sin/cos of a sum",
        denominators.len()
    )
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut path = None;
    let (mut stop, mut trace, mut repeats, mut sets) = (None, false, 3usize, Vec::new());
    while let Some(a) = args.next() {
        match a.as_str() {
            "--stop" => stop = args.next().and_then(|v| v.parse::<f64>().ok()),
            "--trace" => trace = true,
            "--repeats" => repeats = args.next().and_then(|v| v.parse().ok()).unwrap_or(3),
            "--set" => {
                let kv = args.next().unwrap_or_default();
                let (k, v) = kv.split_once('=').expect("--set NAME=VALUE");
                sets.push((k.to_string(), v.parse::<f64>().expect("a number")));
            }
            _ => path = Some(a),
        }
    }
    let path = path.expect("a model file");
    let src = std::fs::read_to_string(&path).expect("readable model");
    let t = Instant::now();
    let loaded =
        ergon_engine::load_with(&src, &sets).unwrap_or_else(|_| panic!("{path} does not load"));
    let t_load = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let compiled = ergon_engine::compile(loaded.model, Backend::Jit).expect("compiles");
    let t_compile = t.elapsed().as_secs_f64();
    let opts = RunOptions {
        overrides: sets.clone(),
        ..RunOptions::default()
    };
    let t = Instant::now();
    let (values, _sim, _method, mut settings) = compiled.prepare(&opts).expect("prepares");
    let t_prepare = t.elapsed().as_secs_f64();
    if let Some(s) = stop {
        settings.t1 = s;
    }
    println!("load {t_load:.4} s, compile {t_compile:.4} s, prepare {t_prepare:.4} s");
    println!(
        "dynamics tape: {} instructions: {}",
        compiled.dynamics_program().insts.len(),
        histogram(compiled.dynamics_program())
    );
    println!(
        "rates tape: {} instructions: {}",
        compiled.rates_program().insts.len(),
        histogram(compiled.rates_program())
    );
    println!(
        "guards: {} dynamics, {} rates",
        compiled.discs().len(),
        compiled.rate_discs().len()
    );
    let mut times = Vec::new();
    for k in 0..repeats.max(1) {
        let mut sys = compiled.system(&values.params);
        let mut y0 = values.y0();
        let _ = sys.initial_events(settings.t0, &mut y0);
        let mut c = Counting {
            inner: &mut sys,
            rhs: 0,
            guards: 0,
            modes: 0,
            switches: 0,
            jacobians: 0,
            trace: trace && k == 0,
        };
        let mut rows = 0u64;
        let t = Instant::now();
        let stats = integrate(&mut c, &y0, &settings, &mut |_, _, _| {
            rows += 1;
            Flow::Continue
        });
        times.push(t.elapsed().as_secs_f64());
        if k == 0 {
            match stats {
                Ok(s) => println!("stats: {s:?}"),
                Err(e) => println!("failed: {e}"),
            }
            println!(
                "calls: rhs {}, guards {}, update_modes {}, after_switch {}, jacobian {}, rows {rows}",
                c.rhs, c.guards, c.modes, c.switches, c.jacobians
            );
            let runs = c.inner.evals;
            println!("dynamics program runs: {runs}");
        }
    }
    println!(
        "integrate {:.4} s (median of {})",
        median(times),
        repeats.max(1)
    );
}
