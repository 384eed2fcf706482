//! Micro-benchmarks of one step of each integrator on a hand-written system: a chain of ten
//! unit masses joined by unit springs, with a cubic spring at the free end (dim 20), so a
//! step costs the method's arithmetic rather than an expensive right-hand side.
//!
//! A step is timed as a run of `STEPS` fixed steps divided by `STEPS` (fixed steps, so every
//! method does the same number of steps and the driver's overhead is shared out).
//!
//! `cargo bench -p ergon-solve --bench steps`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ergon_solve::{integrate, Flow, Method, OdeSystem, Settings, SystemError};
use std::hint::black_box;
use std::time::Duration;

const STEPS: u32 = 100;
const MASSES: usize = 10;

struct Chain;

impl OdeSystem for Chain {
    fn dim(&self) -> usize {
        2 * MASSES
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        let (x, v) = y.split_at(MASSES);
        for i in 0..MASSES {
            let left = if i == 0 { 0.0 } else { x[i - 1] };
            let right = if i + 1 == MASSES { x[i] } else { x[i + 1] };
            dy[i] = v[i];
            dy[MASSES + i] = left - 2.0 * x[i] + right;
        }
        dy[2 * MASSES - 1] -= x[MASSES - 1].powi(3);
        Ok(())
    }
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("one step (chain of 10)");
    let methods = [
        "euler", "rk4", "dopri5", "dop853", "leans1", "leans2", "leans3", "leans4", "leans5",
        "leans6", "leans7", "rodas",
    ];
    let y0: Vec<f64> = (0..2 * MASSES).map(|k| 0.01 * k as f64).collect();
    let h = 1e-3;
    for name in methods {
        let method = Method::from_name(name).expect("a known method");
        let settings = Settings {
            t0: 0.0,
            t1: h * f64::from(STEPS),
            print_interval: h * f64::from(STEPS),
            method,
            fixed_step: Some(h),
            ..Settings::default()
        };
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let start = std::time::Instant::now();
                    let stats = integrate(&mut Chain, black_box(&y0), &settings, &mut |_, _, _| {
                        Flow::Continue
                    })
                    .expect("the chain integrates");
                    total += start.elapsed();
                    assert!(
                        stats.steps >= u64::from(STEPS),
                        "{name}: {} steps",
                        stats.steps
                    );
                }
                total / STEPS
            })
        });
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
