//! The common interface of the interpreter and the JIT.

/// Anything that evaluates a program: `outputs[k]` receives the value of register
/// `outputs[k]` of the program for the given inputs.
///
/// `inputs.len()` must equal [`n_inputs`](Evaluate::n_inputs) and `outputs.len()` must
/// equal [`n_outputs`](Evaluate::n_outputs). On a length mismatch nothing is evaluated
/// and every element of `outputs` is set to NaN, so the mistake cannot go unnoticed
/// and cannot read or write out of bounds.
pub trait Evaluate: Send {
    /// Evaluates the program.
    fn eval(&mut self, inputs: &[f64], outputs: &mut [f64]);
    /// Number of inputs the program reads.
    fn n_inputs(&self) -> usize;
    /// Number of outputs the program writes.
    fn n_outputs(&self) -> usize;
}

/// Checks slice lengths; on mismatch poisons `outputs` and reports the first bad slice.
pub(crate) fn check_lengths(
    inputs: &[f64],
    outputs: &mut [f64],
    n_inputs: usize,
    n_outputs: usize,
) -> Result<(), crate::TapeError> {
    let err = if inputs.len() != n_inputs {
        crate::TapeError::LengthMismatch {
            which: "inputs",
            got: inputs.len(),
            expected: n_inputs,
        }
    } else if outputs.len() != n_outputs {
        crate::TapeError::LengthMismatch {
            which: "outputs",
            got: outputs.len(),
            expected: n_outputs,
        }
    } else {
        return Ok(());
    };
    outputs.fill(f64::NAN);
    Err(err)
}
