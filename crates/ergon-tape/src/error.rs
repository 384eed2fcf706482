//! Errors produced while checking, interpreting or compiling a [`Program`](crate::Program).

use thiserror::Error;

/// Everything that can go wrong when a program is validated, prepared or compiled.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TapeError {
    /// An instruction reads a register that is not defined before it.
    #[error("instruction {inst} reads register {operand}, which is not defined before it")]
    ForwardReference {
        /// Index of the offending instruction.
        inst: usize,
        /// The register it tried to read.
        operand: u32,
    },
    /// An `Input` instruction names an input slot past `n_inputs`.
    #[error("instruction {inst} reads input {input}, but the program has only {n_inputs} inputs")]
    InputOutOfRange {
        /// Index of the offending instruction.
        inst: usize,
        /// The input slot it names.
        input: u32,
        /// Number of inputs the program declares.
        n_inputs: usize,
    },
    /// An output names a register the program does not define.
    #[error(
        "output {output} names register {reg}, but the program defines only {n_regs} registers"
    )]
    OutputOutOfRange {
        /// Position in `outputs`.
        output: usize,
        /// The register it names.
        reg: u32,
        /// Number of instructions (registers) in the program.
        n_regs: usize,
    },
    /// The program is too large to be addressed by `u32` registers or `i32` byte offsets.
    #[error("program too large: {what} = {count}")]
    TooLarge {
        /// Which quantity overflowed (instructions, inputs or outputs).
        what: &'static str,
        /// Its value.
        count: usize,
    },
    /// An evaluation was called with slices of the wrong length.
    #[error("{which} slice has length {got}, expected {expected}")]
    LengthMismatch {
        /// `"inputs"` or `"outputs"`.
        which: &'static str,
        /// Length that was passed.
        got: usize,
        /// Length the program requires.
        expected: usize,
    },
    /// The host is not supported by Cranelift, or Cranelift rejected the generated code.
    #[error("JIT compilation failed: {0}")]
    Jit(String),
}
