//! `ergon`: the command-line tool. A thin layer over the libraries: it parses flags, reads
//! files, renders diagnostics, prints tables and picks exit codes (0 success, 1 invalid model
//! or input, 2 failed simulation). Everything else lives in the library crates.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use ergon_engine::{Backend, Compiled, EngineError, Run, RunOptions};
use ergon_output::{NumberFormat, PlotOptions, Table};

#[derive(Parser)]
#[command(name = "ergon", version, about = "Simulate dynamic systems from energy statements", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a model and print its diagnostics.
    Check {
        /// The model file (.erg).
        model: PathBuf,
    },
    /// Derive and print the equations of motion M*q'' = f.
    Derive {
        /// The model file (.erg).
        model: PathBuf,
        /// Print LaTeX instead of plain text.
        #[arg(long)]
        latex: bool,
    },
    /// Simulate a model and print the time history.
    Run(RunArgs),
}

#[derive(Args)]
struct RunArgs {
    /// The model file (.erg).
    model: PathBuf,
    /// Write the time history as CSV to this file.
    #[arg(short = 'o', long = "output", value_name = "FILE.csv")]
    output: Option<PathBuf>,
    /// Plot the outputs against time into this file (.png or .svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Integration method: euler, rk4, dopri5, dop853, leans1 ... leans7.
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
    /// Number format of the printed table, printf style (for example %12.6e).
    #[arg(long)]
    format: Option<String>,
    /// Do not print the table (CSV and plot are still written).
    #[arg(short, long)]
    quiet: bool,
    /// Print solver statistics to stderr.
    #[arg(long)]
    stats: bool,
    /// Evaluate with the tape interpreter instead of native code.
    #[arg(long, hide = true)]
    interpret: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { model } => check(&model),
        Command::Derive { model, latex } => derive(&model, latex),
        Command::Run(args) => run(&args),
    }
}

/// A failure already reported to the user, with its exit code.
struct Exit(u8);

fn report_error(message: &str) {
    eprintln!("error: {message}");
}

fn read(path: &Path) -> Result<String, Exit> {
    let bytes = std::fs::read(path).map_err(|e| {
        report_error(&format!("cannot read `{}`: {e}", path.display()));
        Exit(1)
    })?;
    String::from_utf8(bytes).map_err(|e| {
        report_error(&format!(
            "`{}` is not a text file (invalid UTF-8 at byte {})",
            path.display(),
            e.utf8_error().valid_up_to()
        ));
        Exit(1)
    })
}

fn render(diags: &[ergon_syntax::Diagnostic], source: &str, path: &Path) {
    if diags.is_empty() {
        return;
    }
    let color = std::io::stderr().is_terminal();
    eprint!(
        "{}",
        ergon_syntax::render(diags, source, &path.display().to_string(), color)
    );
}

fn load(path: &Path) -> Result<(String, ergon_engine::Loaded), Exit> {
    let source = read(path)?;
    match ergon_engine::load(&source) {
        Ok(loaded) => {
            render(&loaded.warnings, &source, path);
            Ok((source, loaded))
        }
        Err(diags) => {
            render(&diags, &source, path);
            Err(Exit(1))
        }
    }
}

fn engine_error(e: &EngineError, source: &str, path: &Path) -> Exit {
    match e.to_diagnostic() {
        Some(d) => render(&[d], source, path),
        None => report_error(&e.to_string()),
    }
    Exit(1)
}

fn compile(path: &Path, backend: Backend) -> Result<(String, Compiled), Exit> {
    let (source, loaded) = load(path)?;
    let compiled = ergon_engine::compile(loaded.model, backend)
        .map_err(|e| engine_error(&e, &source, path))?;
    Ok((source, compiled))
}

fn finish(r: Result<(), Exit>) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(Exit(code)) => ExitCode::from(code),
    }
}

fn check(path: &Path) -> ExitCode {
    finish((|| {
        let (source, compiled) = compile(path, Backend::Interpreter)?;
        let m = &compiled.model;
        compiled
            .prepare(&RunOptions::default())
            .map_err(|e| engine_error(&e, &source, path))?;
        println!(
            "{}: ok ({} coordinate{}, {} parameter{})",
            path.display(),
            m.coords.len(),
            if m.coords.len() == 1 { "" } else { "s" },
            m.params.len(),
            if m.params.len() == 1 { "" } else { "s" }
        );
        Ok(())
    })())
}

fn derive(path: &Path, latex: bool) -> ExitCode {
    finish((|| {
        let (_, mut compiled) = compile(path, Backend::Interpreter)?;
        let text = if latex {
            ergon_engine::equations_latex(&mut compiled)
        } else {
            ergon_engine::equations_text(&mut compiled)
        };
        print!("{text}");
        Ok(())
    })())
}

fn parse_set(s: &str) -> Result<(String, f64), Exit> {
    let Some((name, value)) = s.split_once('=') else {
        report_error(&format!("--set `{s}`: expected NAME=VALUE"));
        return Err(Exit(1));
    };
    let value = value.trim();
    match value.parse::<f64>() {
        Ok(v) => Ok((name.trim().to_string(), v)),
        Err(_) => {
            report_error(&format!("--set {name}: `{value}` is not a number"));
            Err(Exit(1))
        }
    }
}

fn run(args: &RunArgs) -> ExitCode {
    finish(run_inner(args))
}

fn run_inner(args: &RunArgs) -> Result<(), Exit> {
    let format = match &args.format {
        Some(f) => NumberFormat::parse_printf(f).map_err(|e| {
            report_error(&format!("--format `{f}`: {e}"));
            Exit(1)
        })?,
        None => NumberFormat::default(),
    };
    let overrides = args
        .set
        .iter()
        .map(|s| parse_set(s))
        .collect::<Result<Vec<_>, _>>()?;
    let backend = if args.interpret {
        Backend::Interpreter
    } else {
        Backend::Jit
    };
    let (source, compiled) = compile(&args.model, backend)?;
    let opts = RunOptions {
        overrides,
        method: args.method.clone(),
        rtol: args.rtol,
        atol: args.atol,
        error: args.error.clone(),
        nmax: args.nmax,
    };
    let run = compiled
        .run(&opts)
        .map_err(|e| engine_error(&e, &source, &args.model))?;
    for n in &run.notices {
        eprintln!("note: {n}");
    }
    let title = if compiled.model.title.is_empty() {
        args.model
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    } else {
        compiled.model.title.clone()
    };
    let table = to_table(&run, &title);
    if !args.quiet {
        let stdout = std::io::stdout();
        let mut lock = stdout.lock();
        let _ = ergon_output::write_listing(&mut lock, &table, &format);
        let _ = lock.flush();
    }
    if args.stats {
        let s = &run.stats;
        eprintln!(
            "method {}: {} steps ({} rejected), {} right-hand-side evaluations, {} switches",
            run.method.name(),
            s.steps,
            s.rejected,
            s.rhs_evals,
            s.switches
        );
    }
    let mut code = 0;
    if let Some(out) = &args.output {
        let written = match &run.failure {
            None => ergon_output::write_csv(out, &table),
            Some(f) => write_incomplete(out, &table, &f.message),
        };
        if let Err(e) = written {
            report_error(&format!("cannot write `{}`: {e}", out.display()));
            code = 1;
        }
    }
    if let Some(p) = &args.plot {
        if table.rows.is_empty() {
            report_error("nothing to plot: no rows were computed");
        } else {
            let opts = PlotOptions {
                title: title.clone(),
                x_label: "t".into(),
                y_label: String::new(),
                ..PlotOptions::default()
            };
            let cols: Vec<usize> = (1..table.columns.len()).collect();
            if let Err(e) = ergon_output::plot(p, &table, &cols, &opts) {
                report_error(&format!("cannot write the plot `{}`: {e}", p.display()));
                code = 1;
            }
        }
    }
    if let Some(f) = &run.failure {
        report_error(&format!("the simulation failed: {}", f.message));
        let kept = match &args.output {
            Some(out) => format!("; they are in `{}`, marked incomplete", out.display()),
            None => String::new(),
        };
        eprintln!(
            "note: {} rows were computed before the failure{kept}",
            run.rows.len()
        );
        return Err(Exit(2));
    }
    if code != 0 {
        return Err(Exit(code));
    }
    Ok(())
}

fn to_table(run: &Run, title: &str) -> Table {
    let mut t = Table::new(title, run.columns.clone());
    for r in &run.rows {
        t.push(r);
    }
    t
}

fn write_incomplete(
    path: &Path,
    table: &Table,
    reason: &str,
) -> Result<(), ergon_output::OutputError> {
    let mut sink = ergon_output::CsvSink::create(path, &table.columns)?;
    for r in &table.rows {
        sink.push(r)?;
    }
    sink.finish_incomplete(reason)
}
