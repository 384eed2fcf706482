//! Compile times of random programs of 1k, 10k and 100k instructions, and the cost of one
//! evaluation, interpreter vs JIT (including a 150-instruction program).
//!
//! `cargo run --release -p ergon-tape --example compile_times`

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::{Duration, Instant};

use common::{random_program, same, Rng};
use ergon_tape::{Evaluate, Interpreter, JitFunction, JitOptions, Program, TapeError};

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut best = Duration::MAX;
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed());
        last = Some(r);
    }
    (best, last.expect("at least one run"))
}

fn ns_per_call(e: &mut dyn Evaluate, inputs: &[f64], calls: usize) -> f64 {
    let mut out = vec![0.0; e.n_outputs()];
    let (t, ()) = best_of(3, || {
        for _ in 0..calls {
            e.eval(std::hint::black_box(inputs), &mut out);
        }
    });
    t.as_nanos() as f64 / calls as f64
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() -> Result<(), TapeError> {
    let mut rng = Rng::new(0x5eed);
    let default = JitOptions {
        verify: false,
        ..JitOptions::default()
    };
    let fast = JitOptions::fast_compile();
    println!(
        "{:>7} {:>7} {:>9} {:>11} {:>11} {:>9} {:>9} {:>9}",
        "insts", "after", "optimize", "jit default", "jit fast", "interp", "jit def", "jit fast"
    );
    println!("{:>58} {:>29}", "(compile, ms)", "(one call, µs)");
    for &n in &[1_000usize, 10_000, 100_000] {
        let p: Program = random_program(&mut rng, n, 12);
        let (t_opt, o) = best_of(3, || p.optimize());
        let runs = if n >= 100_000 { 1 } else { 3 };
        let (t_def, f_def) = best_of(runs, || JitFunction::compile_with(&o, &default));
        let (t_fast, f_fast) = best_of(runs, || JitFunction::compile_with(&o, &fast));
        let (mut f_def, mut f_fast) = (f_def?, f_fast?);
        let mut interp = Interpreter::new(&o)?;
        let inputs: Vec<f64> = (0..12).map(|_| rng.unit()).collect();
        let (mut a, mut b) = (vec![0.0; o.outputs.len()], vec![0.0; o.outputs.len()]);
        interp.eval(&inputs, &mut a);
        f_def.call(&inputs, &mut b);
        assert!(a.iter().zip(&b).all(|(&x, &y)| same(x, y)), "JIT disagrees");
        let calls = 2_000_000 / n;
        println!(
            "{:>7} {:>7} {:>9.2} {:>11.2} {:>11.2} {:>9.2} {:>9.2} {:>9.2}",
            n,
            o.insts.len(),
            ms(t_opt),
            ms(t_def),
            ms(t_fast),
            ns_per_call(&mut interp, &inputs, calls) / 1e3,
            ns_per_call(&mut f_def, &inputs, calls) / 1e3,
            ns_per_call(&mut f_fast, &inputs, calls) / 1e3,
        );
    }

    let p = random_program(&mut rng, 150, 6);
    let mut interp = Interpreter::new(&p)?;
    let mut jit = JitFunction::compile_with(&p, &default)?;
    let inputs: Vec<f64> = (0..6).map(|_| rng.unit()).collect();
    println!(
        "150 insts ({} ops, {} outputs): interpreter {:.1} ns/call, JIT {:.1} ns/call",
        p.op_count(),
        p.outputs.len(),
        ns_per_call(&mut interp, &inputs, 200_000),
        ns_per_call(&mut jit, &inputs, 200_000)
    );
    Ok(())
}
