//! Setup shared by the sweep and frequency-response tests: compile a model, expand specs
//! into cases, and a sweep spec with the quiet defaults each test overrides field by field.

// Each test file uses only some of these helpers.
#![allow(dead_code)]

use ergon_engine::{Backend, Compiled, RunOptions};
use ergon_sweep::{cases, Case, ParamSpec, SweepSpec};

/// Load and JIT-compile a model that is known to be valid.
pub fn compile(src: &str) -> Compiled {
    let loaded = ergon_engine::load(src).unwrap_or_else(|d| panic!("{d:?}"));
    ergon_engine::compile(loaded.model, Backend::Jit).unwrap()
}

/// The cases of a sweep given as `--param` specs.
pub fn sweep_of(specs: &[&str]) -> Vec<Case> {
    let specs: Vec<ParamSpec> = specs.iter().map(|s| ParamSpec::parse(s).unwrap()).collect();
    cases(&specs).unwrap()
}

/// A sweep with no response, one thread and no kept runs; tests change what they exercise
/// with struct-update syntax so the field that matters stands out.
pub fn spec_for<'a>(
    compiled: &'a Compiled,
    cases: &'a [Case],
    base: &'a RunOptions,
) -> SweepSpec<'a> {
    SweepSpec {
        compiled,
        cases,
        base,
        response: None,
        threads: 1,
        keep_runs: false,
    }
}
