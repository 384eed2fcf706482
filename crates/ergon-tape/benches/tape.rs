//! Micro-benchmarks of the tape: the optimiser (CSE + dead code) on a program with the
//! redundancy a naive lowering leaves, one evaluation by the interpreter and by the JIT, and
//! the JIT compilation itself.
//!
//! The program is the n-link pendulum's M and f written the naive way (every sine and cosine
//! recomputed where it is used), so the optimiser has real work to do.
//!
//! `cargo bench -p ergon-tape --bench tape`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ergon_tape::{Evaluate, Inst, Interpreter, JitFunction, Program, Reg, UnaryFn};
use std::hint::black_box;

struct Builder {
    insts: Vec<Inst>,
}

impl Builder {
    fn push(&mut self, i: Inst) -> Reg {
        self.insts.push(i);
        (self.insts.len() - 1) as Reg
    }
}

/// Inputs `[q, q']`; outputs M (upper triangle, row-major) and f, with m = l = 1, g = 9.81.
fn naive_nlink(n: usize) -> Program {
    let mut b = Builder { insts: Vec::new() };
    let q: Vec<Reg> = (0..n).map(|k| b.push(Inst::Input(k as u32))).collect();
    let w: Vec<Reg> = (0..n)
        .map(|k| b.push(Inst::Input((n + k) as u32)))
        .collect();
    let mut mass = Vec::new();
    let mut f = Vec::new();
    for i in 0..n {
        let g = b.push(Inst::Const(-9.81 * (n - i) as f64));
        let si = b.push(Inst::Unary(UnaryFn::Sin, q[i]));
        let mut fi = b.push(Inst::Mul(g, si));
        for j in 0..n {
            let weight = b.push(Inst::Const((n - i.max(j)) as f64));
            let d = b.push(Inst::Sub(q[i], q[j]));
            let s = b.push(Inst::Unary(UnaryFn::Sin, d));
            let w2 = b.push(Inst::Mul(w[j], w[j]));
            let t1 = b.push(Inst::Mul(weight, s));
            let t2 = b.push(Inst::Mul(t1, w2));
            fi = b.push(Inst::Sub(fi, t2));
            if j >= i {
                let d = b.push(Inst::Sub(q[i], q[j]));
                let c = b.push(Inst::Unary(UnaryFn::Cos, d));
                mass.push(b.push(Inst::Mul(weight, c)));
            }
        }
        f.push(fi);
    }
    mass.extend(f);
    Program {
        insts: b.insts,
        n_inputs: 2 * n,
        outputs: mass,
    }
}

fn tape(c: &mut Criterion) {
    let mut group = c.benchmark_group("tape nlink");
    for n in [5usize, 20] {
        let p = naive_nlink(n);
        let opt = p.optimize();
        let inputs: Vec<f64> = (0..2 * n).map(|k| 0.1 + 0.05 * k as f64).collect();
        let mut out = vec![0.0; p.outputs.len()];
        group.bench_with_input(BenchmarkId::new("optimize", n), &p, |b, p| {
            b.iter(|| black_box(p.optimize()))
        });
        let mut interp = Interpreter::new(&opt).expect("valid program");
        group.bench_function(BenchmarkId::new("interpret one eval", n), |b| {
            b.iter(|| interp.eval(black_box(&inputs), &mut out))
        });
        let mut jit = JitFunction::compile(&opt).expect("jit");
        group.bench_function(BenchmarkId::new("jit one eval", n), |b| {
            b.iter(|| jit.eval(black_box(&inputs), &mut out))
        });
        group.bench_with_input(BenchmarkId::new("jit compile", n), &opt, |b, opt| {
            b.iter(|| black_box(JitFunction::compile(opt).expect("jit")))
        });
    }
    group.finish();
}

criterion_group!(benches, tape);
criterion_main!(benches);
