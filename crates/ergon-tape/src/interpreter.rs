//! The reference evaluator: one linear pass over the instructions into a register file.

use std::sync::Arc;

use crate::error::TapeError;
use crate::evaluate::{check_lengths, Evaluate};
use crate::inst::{Inst, Reg};
use crate::program::Program;
use crate::semantics as s;

/// Evaluates a program by interpreting its instructions in order. The instructions are
/// shared between clones; each clone has its own register file, reused between calls.
#[derive(Clone, Debug)]
pub struct Interpreter {
    insts: Arc<[Inst]>,
    outputs: Arc<[Reg]>,
    n_inputs: usize,
    regs: Vec<f64>,
}

impl Interpreter {
    /// Prepares an interpreter for a valid program.
    pub fn new(p: &Program) -> Result<Self, TapeError> {
        p.validate()?;
        Ok(Interpreter {
            insts: p.insts.as_slice().into(),
            outputs: p.outputs.as_slice().into(),
            n_inputs: p.n_inputs,
            regs: vec![0.0; p.insts.len()],
        })
    }

    /// Like [`Evaluate::eval`], but reports a length mismatch as an error.
    pub fn try_eval(&mut self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), TapeError> {
        check_lengths(inputs, outputs, self.n_inputs, self.outputs.len())?;
        self.run(inputs);
        for (out, &r) in outputs.iter_mut().zip(self.outputs.iter()) {
            *out = self.regs[r as usize];
        }
        Ok(())
    }

    fn run(&mut self, inputs: &[f64]) {
        let regs = &mut self.regs[..];
        for (i, inst) in self.insts.iter().enumerate() {
            // Validation put every operand before `i` and every input slot in range, and
            // `try_eval` checked `inputs.len()`, so these bounds checks never fire.
            let r = |x: Reg| regs[x as usize];
            let v = match *inst {
                Inst::Const(c) => c,
                Inst::Input(k) => inputs[k as usize],
                Inst::Add(a, b) => r(a) + r(b),
                Inst::Sub(a, b) => r(a) - r(b),
                Inst::Mul(a, b) => r(a) * r(b),
                Inst::Div(a, b) => r(a) / r(b),
                Inst::Neg(a) => -r(a),
                Inst::Powi(a, n) => s::powi(r(a), n),
                Inst::Powf(a, b) => s::powf(r(a), r(b)),
                Inst::Unary(f, a) => s::unary(f, r(a)),
                Inst::Atan2(a, b) => s::atan2(r(a), r(b)),
                Inst::Min(a, b) => s::min(r(a), r(b)),
                Inst::Max(a, b) => s::max(r(a), r(b)),
                Inst::Sign(a, b) => s::sign(r(a), r(b)),
                Inst::Cmp(op, a, b) => s::cmp(op, r(a), r(b)),
                Inst::And(a, b) => s::boolean(s::truth(r(a)) && s::truth(r(b))),
                Inst::Or(a, b) => s::boolean(s::truth(r(a)) || s::truth(r(b))),
                Inst::Not(a) => s::boolean(!s::truth(r(a))),
                Inst::Select(c, a, b) => {
                    if s::truth(r(c)) {
                        r(a)
                    } else {
                        r(b)
                    }
                }
            };
            regs[i] = v;
        }
    }
}

impl Evaluate for Interpreter {
    fn eval(&mut self, inputs: &[f64], outputs: &mut [f64]) {
        // A mismatch has already poisoned `outputs` with NaN; nothing more to do.
        let _ = self.try_eval(inputs, outputs);
    }

    fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    fn n_outputs(&self) -> usize {
        self.outputs.len()
    }
}
