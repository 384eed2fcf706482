//! A straight-line program over `f64` registers, and its validity rules.

use crate::error::TapeError;
use crate::inst::{Inst, Reg};

/// A straight-line SSA program: instruction `i` defines register `i`, every operand names
/// an earlier register, and `outputs[k]` names the register whose value is output `k`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Program {
    /// The instructions, in evaluation order.
    pub insts: Vec<Inst>,
    /// Number of input slots; `Input(k)` requires `k < n_inputs`.
    pub n_inputs: usize,
    /// The registers returned, in output order (repetitions allowed).
    pub outputs: Vec<Reg>,
}

impl Program {
    /// Checks that every operand refers to an earlier register, every `Input` slot is
    /// below `n_inputs` and every output names a defined register.
    pub fn validate(&self) -> Result<(), TapeError> {
        if self.insts.len() > Reg::MAX as usize {
            return Err(TapeError::TooLarge {
                what: "instructions",
                count: self.insts.len(),
            });
        }
        for (i, inst) in self.insts.iter().enumerate() {
            if let Inst::Input(k) = *inst {
                if k as usize >= self.n_inputs {
                    return Err(TapeError::InputOutOfRange {
                        inst: i,
                        input: k,
                        n_inputs: self.n_inputs,
                    });
                }
            }
            if let Some(&operand) = inst
                .operands()
                .as_slice()
                .iter()
                .find(|&&r| r as usize >= i)
            {
                return Err(TapeError::ForwardReference { inst: i, operand });
            }
        }
        if let Some((output, &reg)) = self
            .outputs
            .iter()
            .enumerate()
            .find(|&(_, &r)| r as usize >= self.insts.len())
        {
            return Err(TapeError::OutputOutOfRange {
                output,
                reg,
                n_regs: self.insts.len(),
            });
        }
        Ok(())
    }

    /// Number of arithmetic instructions, i.e. all but `Const` and `Input` (a `Powi` counts
    /// as one, however many multiplications it expands to).
    pub fn op_count(&self) -> usize {
        self.insts
            .iter()
            .filter(|i| !matches!(i, Inst::Const(_) | Inst::Input(_)))
            .count()
    }
}
