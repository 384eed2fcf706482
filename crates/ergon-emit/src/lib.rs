//! Generated simulation programs: this crate owns `ergon emit`, which turns a compiled model
//! (`ergon_engine::Compiled`) into one self-contained, readable program in Fortran, C, Rust or
//! Python that evaluates the tape straight-line (one local per register, so common
//! subexpressions are computed once), solves `M·q'' = f`, integrates with the run's method
//! and settings, and prints the same table as `ergon run`. It depends on the engine, the tape,
//! the solver's settings and tableaux, and the output crate's number formats only; it must not
//! depend on the CLI, files or terminal I/O. The code generators are hand-written because
//! the generated driver must reproduce Ergon's own integrator step for step (print-time
//! landing, the LEANS halve/double rule, Hairer's controller, switch location on frozen
//! modes), which no template or transpiler crate knows about; the driver and scalar helpers
//! of each language are fixed texts in `src/runtime/`, kept beside the Rust ones they mirror,
//! and the rest is one walk (`program.rs`) spelled through each language's `Syntax`.

mod c;
mod error;
mod fortran;
mod insts;
mod names;
mod plan;
mod program;
mod python;
mod rust;
mod syntax;

pub use error::{EmitError, SUPPORTED_METHODS};

use ergon_engine::{Compiled, RunOptions};
use ergon_output::NumberFormat;

/// The language of a generated program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lang {
    /// Fortran 2008 free form (`gfortran -O2 prog.f90 -o prog`).
    Fortran,
    /// C99 (`cc -O2 prog.c -o prog -lm`).
    C,
    /// Rust, one file without dependencies (`rustc -O prog.rs`).
    Rust,
    /// Python 3, standard library only (`python3 prog.py`).
    Python,
}

impl Lang {
    /// Parses `fortran`, `c`, `rust` or `python` (ASCII case ignored; `f90`, `rs`, `py` too).
    pub fn from_name(s: &str) -> Option<Lang> {
        match s.to_ascii_lowercase().as_str() {
            "fortran" | "f90" => Some(Lang::Fortran),
            "c" => Some(Lang::C),
            "rust" | "rs" => Some(Lang::Rust),
            "python" | "py" => Some(Lang::Python),
            _ => None,
        }
    }

    /// The usual file extension of a program in this language.
    pub fn extension(self) -> &'static str {
        match self {
            Lang::Fortran => "f90",
            Lang::C => "c",
            Lang::Rust => "rs",
            Lang::Python => "py",
        }
    }
}

/// What to generate.
#[derive(Clone, Debug)]
pub struct EmitOptions {
    /// The target language.
    pub lang: Lang,
    /// The run whose values, method and settings the program reproduces.
    pub run: RunOptions,
    /// Number format of the printed table; `None` is what `ergon run` prints by default
    /// ([`NumberFormat::default`]).
    pub format: Option<NumberFormat>,
    /// The model's file name, for the header comment and as the title of an untitled model
    /// (its stem, as `ergon run` does).
    pub source_name: String,
    /// The derived equations as `ergon derive` prints them
    /// (`ergon_engine::equations_text`), copied into the header comment when given.
    pub equations: Option<String>,
    /// Header names of the printed table instead of `t` and the output names (a deck's
    /// print list, `T, Q1, DQ1DT`); ignored unless there is one per column.
    pub column_names: Option<Vec<String>>,
}

/// Whether [`emit`] can write a program for this model and these options, without writing
/// it: a caller that computes something dear for the program (the listing of the equations)
/// checks first, so that an unsupported model gets its error at once.
pub fn check(compiled: &Compiled, opts: &EmitOptions) -> Result<(), EmitError> {
    plan::Plan::new(compiled, opts).map(|_| ())
}

/// Writes the program text for `compiled` run with `opts`.
pub fn emit(compiled: &Compiled, opts: &EmitOptions) -> Result<String, EmitError> {
    let plan = plan::Plan::new(compiled, opts)?;
    let syntax: &dyn syntax::Syntax = match opts.lang {
        Lang::C => &c::C,
        Lang::Rust => &rust::Rust,
        Lang::Python => &python::Python,
        Lang::Fortran => &fortran::Fortran,
    };
    Ok(program::write(&plan, syntax))
}
