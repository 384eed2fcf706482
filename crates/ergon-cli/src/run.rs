//! `ergon run`: simulate, print the table, write CSV and plots.

use std::io::Write;

use ergon_engine::{Backend, Run, RunOptions};
use ergon_output::{NumberFormat, PlotOptions, Table};

use crate::input::Input;
use crate::{report_error, Exit, RunArgs, SolverArgs};

/// The run options given by flags.
pub fn run_options(s: &SolverArgs) -> Result<RunOptions, Exit> {
    let overrides = s
        .set
        .iter()
        .map(|v| parse_set(v))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(RunOptions {
        overrides,
        method: s.method.clone(),
        rtol: s.rtol,
        atol: s.atol,
        error: s.error.clone(),
        nmax: s.nmax,
    })
}

/// `NAME=VALUE` of `--set`.
pub(crate) fn parse_set(s: &str) -> Result<(String, f64), Exit> {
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

/// The number format of the printed table: `--format`, else the 1973 listing's E10.2 for a
/// deck and `%14.6e` for a model.
pub fn number_format(flag: Option<&str>, input: &Input) -> Result<NumberFormat, Exit> {
    match flag {
        Some(f) => NumberFormat::parse_printf(f).map_err(|e| {
            report_error(&format!("--format `{f}`: {e}"));
            Exit(1)
        }),
        None if input.deck.is_some() => Ok(NumberFormat::FortranE {
            width: 10,
            decimals: 2,
        }),
        None => Ok(NumberFormat::default()),
    }
}

pub fn run(args: &RunArgs) -> Result<(), Exit> {
    if let Some(cards) = &args.cards {
        return crate::cards::run_cards(args, cards);
    }
    let mut opts = run_options(&args.solver)?;
    // A parameter file's values come first, so `--set` wins over them.
    let params = crate::params::load(args.params.as_deref())?;
    if let Some(p) = &params {
        opts.overrides.splice(0..0, p.overrides.iter().cloned());
    }
    let backend = if args.interpret {
        Backend::Interpreter
    } else {
        Backend::Jit
    };
    let (input, compiled) =
        crate::params::compile(&args.model, backend, &opts.overrides, params.as_ref())?;
    let format = number_format(args.format.as_deref(), &input)?;
    let run = compiled.run(&opts).map_err(|e| input.engine_error(&e))?;
    for n in &run.notices {
        eprintln!("note: {n}");
    }
    let title = input.title(&compiled);
    let table = to_table(&run, &title, &input);
    if !args.quiet {
        let stdout = std::io::stdout();
        let mut lock = stdout.lock();
        let _ = ergon_output::write_listing(&mut lock, &table, &format);
        let _ = lock.flush();
    }
    for w in &run.warnings {
        eprintln!("{}", warning_line(w));
    }
    if let Some((at, message)) = &run.stopped {
        // A stop is the model's own ending (DDTS aborts a case this way), not a failure.
        eprintln!("note: stopped at t = {at}: {message}");
    }
    if let Some(at) = run.stats.stiff_switch_at {
        eprintln!("note: the problem became stiff at t = {at}; continued with rodas");
    }
    if run.stats.jacobian_fd {
        eprintln!("note: the Jacobian was formed by finite differences");
    }
    if args.stats {
        let s = &run.stats;
        let mut line = format!(
            "method {}: {} steps ({} rejected), {} right-hand-side evaluations, {} switches",
            run.method.name(),
            s.steps,
            s.rejected,
            s.rhs_evals,
            s.switches
        );
        if s.jacobian_evals > 0 {
            line.push_str(&format!(
                ", {} Jacobians, {} LU factorizations",
                s.jacobian_evals, s.lu_factorizations
            ));
        }
        eprintln!("{line}");
        for l in crate::event_log::count_lines(&run, &compiled, &input) {
            eprintln!("{l}");
        }
    }
    let mut code = 0;
    if let Some(path) = &args.events {
        if let Err(e) = crate::event_log::write_event_log(path, &run, &compiled, &input) {
            report_error(&format!("cannot write `{}`: {e}", path.display()));
            code = 1;
        }
    }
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
            let time = time_column(&input);
            let opts = PlotOptions {
                title: title.clone(),
                x_label: table.columns.get(time).cloned().unwrap_or_default(),
                y_label: String::new(),
                ..PlotOptions::default()
            };
            let cols: Vec<usize> = (0..table.columns.len()).filter(|&c| c != time).collect();
            let plotted = if time == 0 {
                ergon_output::plot(p, &table, &cols, &opts)
            } else {
                // A deck's print list need not start with T: plot against the time column.
                let mut t = Table::new(
                    &table.title,
                    std::iter::once("T".to_string())
                        .chain(cols.iter().map(|&c| table.columns[c].clone())),
                );
                for r in &table.rows {
                    let row: Vec<f64> = std::iter::once(r[time])
                        .chain(cols.iter().map(|&c| r[c]))
                        .collect();
                    t.push(&row);
                }
                ergon_output::plot(p, &t, &(1..t.columns.len()).collect::<Vec<_>>(), &opts)
            };
            if let Err(e) = plotted {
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

/// The column of the time in the table of [`to_table`].
fn time_column(input: &Input) -> usize {
    match &input.deck {
        Some(deck) => deck
            .print_list
            .iter()
            .position(|p| p.what == ergon_deck::PrintWhat::Time)
            .unwrap_or(usize::MAX),
        None => 0,
    }
}

/// The table of a run: `t` and the outputs for a model; exactly the print list (`T`, `Q1`,
/// `DQ1DT`, ...) for a deck.
pub fn to_table(run: &Run, title: &str, input: &Input) -> Table {
    let Some(deck) = &input.deck else {
        let mut t = Table::new(title, run.columns.clone());
        for r in &run.rows {
            t.push(r);
        }
        return t;
    };
    let index: Vec<usize> = deck
        .print_list
        .iter()
        .map(|p| match p.what {
            ergon_deck::PrintWhat::Time => 0,
            _ => run
                .columns
                .iter()
                .position(|c| *c == p.name)
                .unwrap_or(usize::MAX),
        })
        .collect();
    let mut t = Table::new(title, deck.print_list.iter().map(|p| p.name.clone()));
    for r in &run.rows {
        let row: Vec<f64> = index
            .iter()
            .map(|&i| r.get(i).copied().unwrap_or(f64::NAN))
            .collect();
        t.push(&row);
    }
    t
}

fn write_incomplete(
    path: &std::path::Path,
    table: &Table,
    reason: &str,
) -> Result<(), ergon_output::OutputError> {
    let mut sink = ergon_output::CsvSink::create(path, &table.columns)?;
    for r in &table.rows {
        sink.push(r)?;
    }
    sink.finish_incomplete(reason)
}

/// `warning: at t = 0.25: MESSAGE` for a `warn` event, with how often it fired after.
pub fn warning_line(w: &ergon_engine::Warning) -> String {
    match w.count {
        1 => format!("warning: at t = {}: {}", w.t, w.message),
        n => format!("warning: at t = {}: {} ({n} times in all)", w.t, w.message),
    }
}
