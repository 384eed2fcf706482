//! Reading an input file: a model (`.erg`) or a 1973 card deck, recognised by its `.deck`
//! extension or by its first card, and loading it with its diagnostics rendered.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use ergon_deck::Deck;
use ergon_engine::{Backend, Compiled, EngineError, Loaded};
use ergon_syntax::Diagnostic;

use crate::{report_error, Exit};

/// An input file, read and recognised.
pub struct Input {
    /// Where it came from.
    pub path: PathBuf,
    /// Its text (diagnostics point into it).
    pub text: String,
    /// The deck, when the input is a card deck.
    pub deck: Option<Deck>,
}

impl Input {
    /// The title of tables and plots: the model's or deck's, else the file stem.
    pub fn title(&self, compiled: &Compiled) -> String {
        if !compiled.model.title.is_empty() {
            return compiled.model.title.clone();
        }
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// Render diagnostics against this input's text.
    pub fn render(&self, diags: &[Diagnostic]) {
        if diags.is_empty() {
            return;
        }
        let color = std::io::stderr().is_terminal();
        eprint!(
            "{}",
            ergon_syntax::render(diags, &self.text, &self.path.display().to_string(), color)
        );
    }

    /// Report an engine error, with its span when it has one. An initialization that does
    /// not converge is a failed simulation (exit 2): the model itself is valid.
    pub fn engine_error(&self, e: &EngineError) -> Exit {
        match e.to_diagnostic() {
            Some(d) => self.render(&[d]),
            None => report_error(&e.to_string()),
        }
        match e {
            EngineError::Init { .. } | EngineError::Consistency { .. } => Exit(2),
            _ => Exit(1),
        }
    }
}

fn is_deck(path: &Path, text: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("deck"))
        || ergon_deck::looks_like_deck(text)
}

/// Read `path` and load it (a deck through `ergon-deck`), rendering warnings; errors are
/// rendered and become exit status 1.
pub fn load(path: &Path, overrides: &[(String, f64)]) -> Result<(Input, Loaded), Exit> {
    let bytes = std::fs::read(path).map_err(|e| {
        report_error(&format!("cannot read `{}`: {e}", path.display()));
        Exit(1)
    })?;
    let deck_by_name = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("deck"));
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) if deck_by_name => {
            // The deck reader explains binary input in its own terms.
            let result = ergon_deck::parse_deck_bytes(e.as_bytes());
            let input = Input {
                path: path.to_path_buf(),
                text: String::from_utf8_lossy(e.as_bytes()).into_owned(),
                deck: None,
            };
            input.render(&result.diagnostics);
            return Err(Exit(1));
        }
        Err(e) => {
            report_error(&format!(
                "`{}` is not a text file (invalid UTF-8 at byte {})",
                path.display(),
                e.utf8_error().valid_up_to()
            ));
            return Err(Exit(1));
        }
    };
    let mut input = Input {
        path: path.to_path_buf(),
        text,
        deck: None,
    };
    let loaded = if is_deck(path, &input.text) {
        let result = ergon_deck::parse_deck(&input.text);
        input.render(&result.diagnostics);
        let Some(deck) = result.deck else {
            return Err(Exit(1));
        };
        let loaded = ergon_engine::load_module_with(&deck.module, &input.text, overrides);
        input.deck = Some(deck);
        loaded
    } else {
        ergon_engine::load_with(&input.text, overrides)
    };
    match loaded {
        Ok(loaded) => {
            input.render(&loaded.warnings);
            Ok((input, loaded))
        }
        Err(diags) => {
            input.render(&diags);
            Err(Exit(1))
        }
    }
}

/// Load and compile `path`, with `--set` overrides of structural parameters applied.
pub fn compile(
    path: &Path,
    backend: Backend,
    overrides: &[(String, f64)],
) -> Result<(Input, Compiled), Exit> {
    let (input, loaded) = load(path, overrides)?;
    let compiled =
        ergon_engine::compile(loaded.model, backend).map_err(|e| input.engine_error(&e))?;
    Ok((input, compiled))
}
