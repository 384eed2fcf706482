//! `ergon`: the command-line tool. A thin layer over the libraries: it parses flags, reads
//! files, renders diagnostics, prints tables and picks exit codes (0 success, 1 invalid model
//! or input, 2 failed simulation). Everything else lives in the library crates.

mod card_output;
mod cards;
mod emit;
mod event_log;
mod input;
mod linearize;
mod params;
mod progress;
mod run;
mod sweep;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use ergon_engine::{Backend, RunOptions};

#[derive(Parser)]
#[command(name = "ergon", version, about = "Simulate dynamic systems from energy statements", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a model or card deck and print its diagnostics.
    Check {
        /// The model file (.erg) or 1973 card deck (.deck).
        model: PathBuf,
    },
    /// Derive and print the equations of motion M*q'' = f.
    Derive {
        /// The model file (.erg) or 1973 card deck (.deck).
        model: PathBuf,
        /// Print LaTeX instead of plain text.
        #[arg(long)]
        latex: bool,
        /// Set a parameter before deriving: --set n=30. A size or a `const` changes the
        /// equations; other parameters stay symbols in them (their names are still checked).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Simulate a model or card deck and print the time history.
    Run(RunArgs),
    /// Convert a 1973 card deck into an equivalent model file.
    Convert {
        /// The card deck.
        deck: PathBuf,
        /// Write the model here instead of to stdout.
        #[arg(short = 'o', long = "output", value_name = "MODEL.erg")]
        output: Option<PathBuf>,
    },
    /// Write a self-contained simulation program (Fortran, C, Rust or Python).
    Emit(emit::EmitArgs),
    /// Linearize about the initial point (or a later time): state matrix, eigenvalues,
    /// natural frequencies and damping ratios.
    Linearize(linearize::LinearizeArgs),
    /// Run the model once per combination of swept values, in parallel: one CSV per case,
    /// summary.csv, and optionally the frequency response with a Bode plot.
    Sweep(sweep::SweepArgs),
}

/// Flags that change how a simulation is run (shared by `run` and `emit`).
#[derive(Args)]
struct SolverArgs {
    /// Integration method: dopri5 (default), dop853, rodas (stiff), auto, euler, rk4,
    /// leans1 ... leans7.
    #[arg(long)]
    method: Option<String>,
    /// Relative error tolerance.
    #[arg(long)]
    rtol: Option<f64>,
    /// Absolute error tolerance.
    #[arg(long)]
    atol: Option<f64>,
    /// Error measure: mixed (atol + rtol*|y|, the default), rel or abs (the 1973 decks' REL, ABS).
    #[arg(long, value_name = "MEASURE")]
    error: Option<String>,
    /// Largest ratio of print interval to integration step (the decks' NMAX).
    #[arg(long)]
    nmax: Option<f64>,
    /// Override a parameter or an initial value: --set k=2.5 --set "q'=0.1".
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
}

#[derive(Args)]
struct RunArgs {
    /// The model file (.erg) or 1973 card deck (.deck).
    model: PathBuf,
    /// Write the time history as CSV to this file.
    #[arg(short = 'o', long = "output", value_name = "FILE.csv")]
    output: Option<PathBuf>,
    /// Plot the outputs against time into this file (.png or .svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    solver: SolverArgs,
    /// Number format of the printed table, printf style (for example %12.6e).
    #[arg(long)]
    format: Option<String>,
    /// Do not print the table (CSV and plot are still written).
    #[arg(short, long)]
    quiet: bool,
    /// Print solver statistics to stderr (with how often each event fired).
    #[arg(long)]
    stats: bool,
    /// Write every event that fired to this file: time, event, the line of its `when`,
    /// action and the values set.
    #[arg(long, value_name = "FILE.csv")]
    events: Option<PathBuf>,
    /// Evaluate with the tape interpreter instead of native code.
    #[arg(long, hide = true)]
    interpret: bool,
    /// Read the run's data from a fixed-format card file (by the model's `cards.layout`) and
    /// run its cases in parallel; `-o` is then the output directory.
    #[arg(long, value_name = "FILE")]
    cards: Option<PathBuf>,
    /// The layout of the card file (default: `cards.layout` beside the model).
    #[arg(long, value_name = "FILE", requires = "cards")]
    layout: Option<PathBuf>,
    /// A parameter file: `NAME = VALUE` lines, arrays `K = 1, 2, 3`, `sim stop = 2`.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Worker threads of a card run (default: one per core).
    #[arg(short = 'j', long = "jobs", value_name = "N", requires = "cards")]
    jobs: Option<usize>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { model } => check(&model),
        Command::Derive { model, latex, set } => derive(&model, latex, &set),
        Command::Run(args) => run::run(&args),
        Command::Convert { deck, output } => convert(&deck, output.as_deref()),
        Command::Emit(args) => emit::emit(&args),
        Command::Linearize(args) => linearize::linearize(&args),
        Command::Sweep(args) => sweep::sweep(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Exit(code)) => ExitCode::from(code),
    }
}

/// A failure already reported to the user, with its exit code.
struct Exit(u8);

/// Writes `text` to stdout. A closed pipe (`ergon derive M | head`) ends the output quietly,
/// as it does for other Unix tools, instead of panicking like `print!`.
pub(crate) fn write_stdout(text: &str) -> Result<(), Exit> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => {
            report_error(&format!("cannot write to standard output: {e}"));
            Err(Exit(1))
        }
    }
}

fn report_error(message: &str) {
    eprintln!("error: {message}");
}

fn check(path: &Path) -> Result<(), Exit> {
    let (input, compiled) = input::compile(path, Backend::Interpreter, &[])?;
    let m = &compiled.model;
    compiled
        .prepare(&RunOptions::default())
        .map_err(|e| input.engine_error(&e))?;
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    write_stdout(&format!(
        "{}: ok ({} coordinate{}, {} parameter{})\n",
        path.display(),
        m.coords.len(),
        plural(m.coords.len()),
        m.params.len(),
        plural(m.params.len()),
    ))
}

fn derive(path: &Path, latex: bool, set: &[String]) -> Result<(), Exit> {
    let overrides = set
        .iter()
        .map(|v| run::parse_set(v))
        .collect::<Result<Vec<_>, _>>()?;
    let (input, mut compiled) = input::compile(path, Backend::Interpreter, &overrides)?;
    // A misspelt name is an error here too, though a value that is not structural leaves
    // the symbolic equations as they are.
    if let Err(e) = compiled.model.values(&overrides) {
        return Err(input.engine_error(&ergon_engine::EngineError::Values(e)));
    }
    let text = if latex {
        ergon_engine::equations_latex(&mut compiled)
    } else {
        ergon_engine::equations_text(&mut compiled)
    };
    write_stdout(&text)
}

fn convert(path: &Path, output: Option<&Path>) -> Result<(), Exit> {
    let (input, _) = input::load(path, &[])?;
    let Some(deck) = &input.deck else {
        report_error(&format!(
            "`{}` is not a card deck (its first card must be DISSIPATIVE SYSTEM or CONSERVATIVE SYSTEM)",
            path.display()
        ));
        return Err(Exit(1));
    };
    let model = ergon_deck::to_erg(deck, &input.text);
    match output {
        Some(out) => std::fs::write(out, model).map_err(|e| {
            report_error(&format!("cannot write `{}`: {e}", out.display()));
            Exit(1)
        }),
        None => write_stdout(&model),
    }
}
