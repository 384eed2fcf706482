//! `validate`, `optimize`, `op_count`, and the checked calling interface.

mod common;

use common::{assert_same, eval_both};
use ergon_tape::{Evaluate, Inst, Interpreter, JitFunction, Program, TapeError, UnaryFn};

fn prog(n_inputs: usize, insts: Vec<Inst>, outputs: Vec<u32>) -> Program {
    Program {
        insts,
        n_inputs,
        outputs,
    }
}

#[test]
fn validate_rejects_forward_and_self_references() {
    let p = prog(
        1,
        vec![Inst::Input(0), Inst::Add(0, 2), Inst::Const(1.0)],
        vec![1],
    );
    assert_eq!(
        p.validate(),
        Err(TapeError::ForwardReference {
            inst: 1,
            operand: 2
        })
    );
    let p = prog(1, vec![Inst::Input(0), Inst::Neg(1)], vec![1]);
    assert_eq!(
        p.validate(),
        Err(TapeError::ForwardReference {
            inst: 1,
            operand: 1
        })
    );
    let p = prog(
        1,
        vec![Inst::Input(0), Inst::Const(2.0), Inst::Select(0, 1, 3)],
        vec![2],
    );
    assert_eq!(
        p.validate(),
        Err(TapeError::ForwardReference {
            inst: 2,
            operand: 3
        })
    );
    assert!(matches!(
        Interpreter::new(&p),
        Err(TapeError::ForwardReference { .. })
    ));
    assert!(matches!(
        JitFunction::compile(&p),
        Err(TapeError::ForwardReference { .. })
    ));
}

#[test]
fn validate_rejects_out_of_range_inputs_and_outputs() {
    let p = prog(2, vec![Inst::Input(0), Inst::Input(2)], vec![1]);
    assert_eq!(
        p.validate(),
        Err(TapeError::InputOutOfRange {
            inst: 1,
            input: 2,
            n_inputs: 2
        })
    );
    assert!(JitFunction::compile(&p).is_err());
    let p = prog(1, vec![Inst::Input(0)], vec![0, 1]);
    assert_eq!(
        p.validate(),
        Err(TapeError::OutputOutOfRange {
            output: 1,
            reg: 1,
            n_regs: 1
        })
    );
    assert!(Interpreter::new(&p).is_err());
    let ok = prog(
        2,
        vec![Inst::Input(1), Inst::Input(0), Inst::Mul(0, 1)],
        vec![2, 0],
    );
    assert_eq!(ok.validate(), Ok(()));
    // An invalid program is left as it is rather than silently repaired.
    let bad = prog(1, vec![Inst::Neg(0)], vec![0]);
    assert_eq!(bad.optimize(), bad);
}

#[test]
fn optimize_merges_duplicates_and_drops_dead_code() {
    // out0 = (x+y)·(y+x) + 2·2, out1 = x+y; one dead sin, duplicate constants and inputs.
    let p = prog(
        2,
        vec![
            Inst::Input(0),               // 0 x
            Inst::Input(1),               // 1 y
            Inst::Add(0, 1),              // 2 x+y
            Inst::Add(1, 0),              // 3 y+x  (same as 2)
            Inst::Mul(2, 3),              // 4
            Inst::Unary(UnaryFn::Sin, 4), // 5 dead
            Inst::Const(2.0),             // 6
            Inst::Const(2.0),             // 7 (same as 6)
            Inst::Mul(6, 7),              // 8
            Inst::Add(4, 8),              // 9
            Inst::Input(0),               // 10 (same as 0)
            Inst::Add(10, 1),             // 11 (same as 2)
            Inst::Sub(0, 1),              // 12 dead
        ],
        vec![9, 11],
    );
    let o = p.optimize();
    assert_eq!(
        o.insts,
        vec![
            Inst::Input(0),
            Inst::Input(1),
            Inst::Add(0, 1),
            Inst::Mul(2, 2),
            Inst::Const(2.0),
            Inst::Mul(4, 4),
            Inst::Add(3, 5),
        ]
    );
    assert_eq!(o.outputs, vec![6, 2]);
    assert_eq!(o.n_inputs, 2);
    assert_eq!((p.op_count(), o.op_count()), (8, 4));
    let inputs = [1.5, -0.25];
    let (a, b) = eval_both(&o, &inputs);
    assert_same("optimized", &a, &[1.25 * 1.25 + 4.0, 1.25]);
    assert_same("jit", &b, &a);
}

#[test]
fn optimize_keeps_distinct_values_apart() {
    // 0.0 / -0.0 and a-b / b-a differ; they must not be merged.
    let p = prog(
        2,
        vec![
            Inst::Input(0),
            Inst::Input(1),
            Inst::Const(0.0),
            Inst::Const(-0.0),
            Inst::Sub(0, 1),
            Inst::Sub(1, 0),
            Inst::Powi(0, 2),
            Inst::Powi(0, 3),
            Inst::Unary(UnaryFn::Sin, 0),
            Inst::Unary(UnaryFn::Cos, 0),
        ],
        vec![2, 3, 4, 5, 6, 7, 8, 9],
    );
    let o = p.optimize();
    assert_eq!(o.insts.len(), p.insts.len());
    let (a, _) = eval_both(&o, &[3.0, 1.0]);
    assert_same(
        "distinct",
        &a,
        &[0.0, -0.0, 2.0, -2.0, 9.0, 27.0, 3f64.sin(), 3f64.cos()],
    );
}

#[test]
fn wrong_slice_lengths_poison_outputs_instead_of_reading_out_of_bounds() {
    let p = prog(
        2,
        vec![Inst::Input(0), Inst::Input(1), Inst::Add(0, 1)],
        vec![2, 2],
    );
    let jit = JitFunction::compile(&p).unwrap();
    let mut interp = Interpreter::new(&p).unwrap();
    let mut out = [7.0, 7.0];
    jit.call(&[1.0], &mut out);
    assert!(out.iter().all(|v| v.is_nan()));
    let mut out = [7.0, 7.0];
    interp.eval(&[1.0, 2.0, 3.0], &mut out);
    assert!(out.iter().all(|v| v.is_nan()));
    let mut short = [7.0];
    assert_eq!(
        jit.try_call(&[1.0, 2.0], &mut short),
        Err(TapeError::LengthMismatch {
            which: "outputs",
            got: 1,
            expected: 2
        })
    );
    assert!(interp.try_eval(&[1.0, 2.0], &mut short).is_err());
    let mut out = [0.0; 2];
    jit.try_call(&[1.0, 2.0], &mut out).unwrap();
    assert_eq!(out, [3.0, 3.0]);
    assert_eq!((jit.n_inputs(), jit.n_outputs()), (2, 2));
}

#[test]
fn empty_and_constant_programs() {
    let empty = Program::default();
    let (a, b) = eval_both(&empty, &[]);
    assert!(a.is_empty() && b.is_empty());
    let p = prog(3, vec![Inst::Const(4.5)], vec![0, 0]);
    let (a, b) = eval_both(&p, &[1.0, 2.0, 3.0]);
    assert_same("const", &a, &[4.5, 4.5]);
    assert_same("const jit", &b, &a);
}

#[test]
fn jit_is_shareable_across_threads_and_outlives_its_original() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<JitFunction>();
    fn assert_send<T: Send + Clone>() {}
    assert_send::<Interpreter>();

    // f(x) = sin(x)·x + x², checked against Rust on every thread.
    let p = prog(
        1,
        vec![
            Inst::Input(0),
            Inst::Unary(UnaryFn::Sin, 0),
            Inst::Mul(1, 0),
            Inst::Powi(0, 2),
            Inst::Add(2, 3),
        ],
        vec![4],
    );
    let original = JitFunction::compile(&p).unwrap();
    let shared = original.clone();
    drop(original);
    std::thread::scope(|s| {
        for t in 0..4 {
            let f = shared.clone();
            s.spawn(move || {
                for i in 0..1000 {
                    let x = t as f64 + i as f64 * 1e-3;
                    let mut out = [0.0];
                    f.call(&[x], &mut out);
                    assert_eq!(out[0].to_bits(), (x.sin() * x + x * x).to_bits());
                }
            });
        }
    });
    // Many short-lived modules: each is freed when dropped.
    for _ in 0..50 {
        let f = JitFunction::compile(&p).unwrap();
        assert!(f.code_size() > 0);
    }
}
