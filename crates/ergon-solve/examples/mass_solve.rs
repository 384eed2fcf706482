//! Repeated mass-matrix solves of the n-link pendulum's matrix at a fixed state, for counting
//! instructions (`valgrind --tool=callgrind`) or timing one solve.
//!
//! `cargo run --release --example mass_solve -p ergon-solve -- 10 100000`

use ergon_solve::MassSolver;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(10);
    let reps: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.7 * i as f64).collect();
    let mut m = Vec::new();
    for i in 0..n {
        for j in i..n {
            m.push((n - j) as f64 * (q[i] - q[j]).cos());
        }
    }
    let mut solver = MassSolver::new(n);
    let mut f = vec![0.0; n];
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for k in 0..reps {
        f.iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v = (i + k % 7) as f64);
        solver.solve(&m, &mut f).expect("solves");
        acc += f[0];
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / reps as f64;
    println!("n = {n}: {ns:.1} ns per solve (checksum {acc:e})");
}
