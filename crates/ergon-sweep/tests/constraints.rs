//! A sweep of a constrained model: each case starts on the constraints (the consistent
//! start of the engine) and equals the single run of that case.

mod common;

use common::{compile, spec_for, sweep_of};
use ergon_engine::RunOptions;
use ergon_sweep::{run_sweep, Status, SweepSpec};

const PENDULUM: &str = r#"
param m = 1, l = 1, g = 9.81, th0 = 0.5
coord x = 0.3, x' = 0
coord y = -0.9, y' = 0
init keep x
T = 1/2*m*(x'^2 + y'^2)
V = m*g*y
constraint rod: x^2 + y^2 = l^2
sim stop = 2, print = 0.1, rtol = 1e-10, atol = 1e-12
output x, y, lambda_rod
"#;

#[test]
fn a_constrained_sweep_equals_its_single_runs() {
    let compiled = compile(PENDULUM);
    let cs = sweep_of(&["x=0.1,0.4,0.7"]);
    let base = RunOptions::default();
    let spec = SweepSpec {
        threads: 2,
        keep_runs: true,
        ..spec_for(&compiled, &cs, &base)
    };
    let reports = run_sweep(&spec, |_| {}).unwrap();
    for r in &reports {
        assert_eq!(r.status, Status::Ok, "{}", r.message);
        let rows = &r.run.as_ref().unwrap().rows;
        let x0 = r.case.values[0].1;
        // `init keep x`: y moved onto the circle below the pivot.
        assert_eq!(rows[0][1], x0);
        assert!((rows[0][2] + (1.0 - x0 * x0).sqrt()).abs() < 1e-14);
        let mut opts = base.clone();
        opts.overrides = r.case.values.clone();
        let single = compiled.run(&opts).unwrap();
        assert_eq!(&single.rows, rows);
    }
}
