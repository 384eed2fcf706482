//! `ergon emit`: write a self-contained simulation program in another language.

use std::path::PathBuf;

use clap::Args;
use ergon_emit::{EmitOptions, Lang};
use ergon_engine::Backend;

use crate::input;
use crate::run::{number_format, run_options};
use crate::{report_error, Exit, SolverArgs};

#[derive(Args)]
pub struct EmitArgs {
    /// The model file (.erg) or 1973 card deck (.deck).
    model: PathBuf,
    /// Target language: fortran, c, rust or python.
    #[arg(long, value_name = "LANG")]
    lang: String,
    /// Write the program here instead of to stdout.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: Option<PathBuf>,
    #[command(flatten)]
    solver: SolverArgs,
    /// Number format of the printed table, printf style (for example %12.6e).
    #[arg(long)]
    format: Option<String>,
}

pub fn emit(args: &EmitArgs) -> Result<(), Exit> {
    let Some(lang) = Lang::from_name(&args.lang) else {
        report_error(&format!(
            "--lang `{}`: use fortran, c, rust or python",
            args.lang
        ));
        return Err(Exit(1));
    };
    let run = run_options(&args.solver)?;
    let (input, mut compiled) = input::compile(&args.model, Backend::Interpreter, &run.overrides)?;
    let format = number_format(args.format.as_deref(), &input)?;
    let mut opts = EmitOptions {
        lang,
        run,
        format: Some(format),
        source_name: args.model.display().to_string(),
        equations: None,
        column_names: deck_columns(&input),
    };
    let refused = |e: ergon_emit::EmitError| {
        report_error(&e.to_string());
        Exit(1)
    };
    // A model the generated programs cannot run is told so before its equations are printed
    // for the program's listing.
    ergon_emit::check(&compiled, &opts).map_err(refused)?;
    opts.equations = Some(ergon_engine::equations_text(&mut compiled));
    let program = ergon_emit::emit(&compiled, &opts).map_err(refused)?;
    match &args.output {
        Some(out) => std::fs::write(out, program).map_err(|e| {
            report_error(&format!("cannot write `{}`: {e}", out.display()));
            Exit(1)
        }),
        None => crate::write_stdout(&program),
    }
}

/// A deck's print list as the table header, when it is `T` followed by the other items in
/// order (how a deck's outputs are laid out); otherwise the model's column names stay.
fn deck_columns(input: &input::Input) -> Option<Vec<String>> {
    let deck = input.deck.as_ref()?;
    let first_is_time = deck
        .print_list
        .first()
        .is_some_and(|p| p.what == ergon_deck::PrintWhat::Time);
    let rest_has_time = deck
        .print_list
        .iter()
        .skip(1)
        .any(|p| p.what == ergon_deck::PrintWhat::Time);
    (first_is_time && !rest_has_time)
        .then(|| deck.print_list.iter().map(|p| p.name.clone()).collect())
}
