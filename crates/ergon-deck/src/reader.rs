//! Reading the cards in order, section by section, as the 1973 program did: the system
//! card, the energies and their END cards, forces, constants, initial conditions, the
//! print list, the title and the eight cards of simulation data.
//!
//! A card that cannot belong to the section being read (a constant card among the forces,
//! another section's END card) means the deck is out of step; that is reported once, at
//! that card, and reading stops, because every later card would be misread too. Problems
//! inside a card are reported and reading goes on, so one run shows them all.

use ergon_syntax::{suggest, Diagnostic, EnergyKind, Expr, Span};

use crate::cards::{Card, EndCard};
use crate::data::Data;
use crate::deck::{DeckKind, PrintItem};
use crate::expr::{check_parens, parse_expr, Uses};
use crate::lex::{lex, Token};
use crate::names::{classify, CoordId, NameKind};

/// Reading cannot go on (the error is already recorded).
pub(crate) struct Fatal;

/// An energy statement.
pub(crate) struct Energy {
    pub kind: EnergyKind,
    pub value: Expr,
    pub uses: Uses,
    /// The first card of the statement.
    pub head: Span,
}

/// A force card.
pub(crate) struct Force {
    pub coord: CoordId,
    pub coord_span: Span,
    /// `F(Q1)` as written.
    pub head: Span,
    pub card: Span,
    pub value: Expr,
    pub uses: Uses,
}

/// A constant card, or an initial-condition card.
pub(crate) struct Value {
    /// The deck name (upper case, blanks removed).
    pub name: String,
    pub name_span: Span,
    pub value: Expr,
    pub card: Span,
}

/// Everything read from a deck whose cards were all in step.
pub(crate) struct Raw {
    pub kind: DeckKind,
    pub energies: Vec<Energy>,
    pub forces: Vec<Force>,
    /// The END OF FORCES card (dissipative decks).
    pub forces_end: Option<Span>,
    pub constants: Vec<Value>,
    pub initials: Vec<Value>,
    /// Names on constant and initial-condition cards that had an error: they are not
    /// reported again as undefined or missing.
    pub attempted: Vec<String>,
    /// Coordinates with a force card that had an error (no "no force card" note).
    pub attempted_forces: Vec<CoordId>,
    pub initials_end: Span,
    pub print: Vec<PrintItem>,
    pub title: String,
    pub title_span: Span,
    pub data: Data,
}

/// The cursor over the cards, and what has been found so far.
pub(crate) struct Reader<'a> {
    pub(crate) deck: &'a str,
    cards: Vec<Card<'a>>,
    next: usize,
    pub(crate) diags: Vec<Diagnostic>,
    pub(crate) attempted: Vec<String>,
    pub(crate) attempted_forces: Vec<CoordId>,
}

impl<'a> Reader<'a> {
    pub fn new(deck: &'a str, cards: Vec<Card<'a>>) -> Self {
        Reader {
            deck,
            cards,
            next: 0,
            diags: Vec::new(),
            attempted: Vec::new(),
            attempted_forces: Vec::new(),
        }
    }

    pub(crate) fn take(&mut self) -> Option<Card<'a>> {
        let card = self.cards.get(self.next).copied();
        self.next += 1;
        card
    }

    pub(crate) fn fatal(&mut self, d: Diagnostic) -> Fatal {
        self.diags.push(d);
        Fatal
    }

    pub(crate) fn error(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// The deck ended where `expected` should have come.
    pub(crate) fn ended(&mut self, expected: &str) -> Fatal {
        let (number, span) = match self.cards.last() {
            Some(c) => (c.number + 1, c.span()),
            None => (1, Span::point(0)),
        };
        self.fatal(Diagnostic::error(
            format!("expected {expected} (card {number}), found the end of the deck"),
            span,
            "the deck ends after this card",
        ))
    }

    pub fn read(&mut self) -> Result<Raw, Fatal> {
        let kind = self.system_card()?;
        let mut energies = Vec::new();
        let mut forces = Vec::new();
        let mut forces_end = None;
        match kind {
            DeckKind::Dissipative => {
                let sections = [
                    (
                        EnergyKind::T,
                        EndCard::KineticEnergy,
                        "the kinetic energy",
                        true,
                    ),
                    (
                        EnergyKind::V,
                        EndCard::PotentialEnergy,
                        "the potential energy",
                        false,
                    ),
                    (
                        EnergyKind::D,
                        EndCard::DissipationFunction,
                        "the dissipation function",
                        false,
                    ),
                ];
                for (kind, end, what, required) in sections {
                    let (body, end_card) = self.energy_section(&[end], what)?;
                    energies.extend(self.energy(kind, what, &body, &end_card, required));
                }
                let (body, end) = self.section(
                    &[EndCard::Forces],
                    "the forces",
                    "a force `F(Qi)=...`",
                    &|c| c.starts_with("F("),
                )?;
                forces = self.forces(&body);
                forces_end = Some(end.span());
            }
            DeckKind::Conservative => {
                let what = "the Lagrangian";
                let ends = [EndCard::Lagrangian, EndCard::KineticPotential];
                let (body, end_card) = self.energy_section(&ends, what)?;
                energies.extend(self.energy(EnergyKind::L, what, &body, &end_card, true));
            }
        }
        let (body, _) = self.section(
            &[EndCard::Constants],
            "the constants",
            "a constant `NAME=value`",
            &|c| {
                c.split_once('=').is_some_and(|(lhs, _)| {
                    matches!(classify(lhs), NameKind::Constant | NameKind::Time)
                })
            },
        )?;
        let constants = self.values(&body, true);
        let (body, initials_end) = self.section(
            &[EndCard::InitialConditions],
            "the initial conditions",
            "an initial condition `Qi=value` or `DQiDT=value`",
            &|c| c.contains('='),
        )?;
        let initials = self.values(&body, false);
        let mut known: Vec<String> = vec!["T".into()];
        for e in &energies {
            for (c, _) in &e.uses.coords {
                known.push(c.name());
                known.push(c.velocity_name());
            }
        }
        let (body, _) = self.section(
            &[EndCard::Print],
            "the print list",
            "a print item (`T`, `Qi` or `DQiDT`)",
            &|c| {
                !c.contains('=')
                    && (classify(c) != NameKind::Constant
                        || suggest(c, known.iter().map(|s| s.as_str())).is_some())
            },
        )?;
        let print = self.print_list(&body);
        let Some(title) = self.take() else {
            return Err(self.ended("the title card"));
        };
        let data = self.data()?;
        if let Some(extra) = self.take() {
            let last = self.cards[self.next - 2].number;
            self.diags.push(Diagnostic::warning(
                format!(
                    "card {}: the deck goes on after the largest allowable error (card {last})",
                    extra.number
                ),
                extra.span(),
                "this card and the ones after it are ignored",
            ));
        }
        Ok(Raw {
            kind,
            energies,
            forces,
            forces_end,
            constants,
            initials,
            attempted: std::mem::take(&mut self.attempted),
            attempted_forces: std::mem::take(&mut self.attempted_forces),
            initials_end: initials_end.span(),
            print,
            title: title.text.trim().to_string(),
            title_span: title.span(),
            data,
        })
    }

    fn system_card(&mut self) -> Result<DeckKind, Fatal> {
        let Some(card) = self.take() else {
            return Err(self.ended("`DISSIPATIVE SYSTEM` or `CONSERVATIVE SYSTEM`"));
        };
        let c = card.compact();
        match c.as_str() {
            "DISSIPATIVESYSTEM" => return Ok(DeckKind::Dissipative),
            "CONSERVATIVESYSTEM" => return Ok(DeckKind::Conservative),
            _ => {}
        }
        let forms = [
            ("DISSIPATIVESYSTEM", "DISSIPATIVE SYSTEM"),
            ("CONSERVATIVESYSTEM", "CONSERVATIVE SYSTEM"),
        ];
        let help = match suggest(&c, forms.iter().map(|f| f.0)) {
            Some(s) => {
                let shown = forms.iter().find(|f| f.0 == s).map_or(s, |f| f.1);
                format!("did you mean `{shown}`?")
            }
            None => "a deck starts with `DISSIPATIVE SYSTEM` (energies and forces) or \
                     `CONSERVATIVE SYSTEM` (a Lagrangian)"
                .to_string(),
        };
        Err(self.fatal(
            Diagnostic::error(
                format!(
                    "card {}: expected `DISSIPATIVE SYSTEM` or `CONSERVATIVE SYSTEM`, found `{}`",
                    card.number,
                    card.quoted()
                ),
                card.span(),
                "not a system card",
            )
            .with_help(help),
        ))
    }

    /// The cards of an energy statement, up to its END card.
    fn energy_section(
        &mut self,
        ends: &[EndCard],
        what: &str,
    ) -> Result<(Vec<Card<'a>>, Card<'a>), Fatal> {
        self.section(ends, what, &format!("more of {what}"), &|c| {
            !c.contains('=')
        })
        .inspect_err(|_| {
            // A `T=` or `V=` in front of the expression is the likelier mistake.
            if let Some(d) = self.diags.last_mut() {
                if d.primary.message.starts_with("does not belong") {
                    d.help = Some(format!(
                        "an energy card holds only the expression, with no `=`; if this card \
                         belongs to the next section, is the `{}` card missing before it?",
                        ends[0].text()
                    ));
                }
            }
        })
    }

    /// The cards up to one of the END cards `ends` (the first is the one named in
    /// messages). `belongs` tells a card of this section from one of a later section.
    fn section(
        &mut self,
        ends: &[EndCard],
        what: &str,
        content: &str,
        belongs: &dyn Fn(&str) -> bool,
    ) -> Result<(Vec<Card<'a>>, Card<'a>), Fatal> {
        let want = ends[0].text();
        let mut body = Vec::new();
        loop {
            let Some(card) = self.take() else {
                return Err(self.ended(&format!("`{want}`")));
            };
            let c = card.compact();
            let n = card.number;
            if let Some(e) = EndCard::exact(&c) {
                if ends.contains(&e) {
                    return Ok((body, card));
                }
                return Err(self.fatal(
                    Diagnostic::error(
                        format!("card {n}: expected `{want}`, found `{}`", e.text()),
                        card.span(),
                        "out of order",
                    )
                    .with_help(format!(
                        "{what} must end with an `{want}` card; is it missing before this card?"
                    )),
                ));
            }
            if let Some(close) = EndCard::misspelled(&c) {
                match close {
                    Some(e) if ends.contains(&e) => {
                        self.error(
                            Diagnostic::error(
                                format!("card {n}: misspelled END card: expected `{want}`"),
                                card.span(),
                                "misspelled",
                            )
                            .with_help(format!("did you mean `{}`?", e.text())),
                        );
                        return Ok((body, card));
                    }
                    Some(e) => {
                        return Err(self.fatal(
                            Diagnostic::error(
                                format!("card {n}: expected `{want}`, found `{}`", card.quoted()),
                                card.span(),
                                "out of order",
                            )
                            .with_help(format!(
                                "this looks like `{}`, but {what} must end with an `{want}` \
                                 card first",
                                e.text()
                            )),
                        ));
                    }
                    None => {
                        return Err(self.fatal(
                            Diagnostic::error(
                                format!("card {n}: expected `{want}`, found `{}`", card.quoted()),
                                card.span(),
                                "not an END card of this deck",
                            )
                            .with_help(format!("{what} ends with an `{want}` card")),
                        ));
                    }
                }
            }
            if !belongs(&c) {
                return Err(self.fatal(
                    Diagnostic::error(
                        format!(
                            "card {n}: expected {content} or `{want}`, found `{}`",
                            card.quoted()
                        ),
                        card.span(),
                        format!("does not belong in {what}"),
                    )
                    .with_help(format!("is the `{want}` card missing before this card?")),
                ));
            }
            body.push(card);
        }
    }

    pub(crate) fn lex(&mut self, cards: &[Card<'_>]) -> Option<Vec<Token>> {
        match lex(self.deck, cards) {
            Ok(t) => Some(t),
            Err(d) => {
                self.error(d);
                None
            }
        }
    }

    fn energy(
        &mut self,
        kind: EnergyKind,
        what: &str,
        body: &[Card<'_>],
        end: &Card<'_>,
        required: bool,
    ) -> Option<Energy> {
        let Some(first) = body.first() else {
            if required {
                self.error(
                    Diagnostic::error(
                        format!("card {}: {what} is empty", end.number),
                        end.span(),
                        "no statement before this card",
                    )
                    .with_help(format!(
                        "write {what} on the cards before `{}`",
                        end.text.trim()
                    )),
                );
            }
            return None;
        };
        let head = first.span();
        let tokens = self.lex(body)?;
        let mut uses = Uses::default();
        let parsed = check_parens(self.deck, &tokens, what)
            .and_then(|()| parse_expr(self.deck, &tokens, what, &mut uses));
        match parsed {
            Ok(value) => Some(Energy {
                kind,
                value,
                uses,
                head,
            }),
            Err(d) => {
                self.error(d);
                None
            }
        }
    }
}
