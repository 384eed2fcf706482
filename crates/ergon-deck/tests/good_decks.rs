//! Every deck in `tests/decks/` reads without errors, its module elaborates, and its
//! converted `.erg` model parses back to the same module (spans aside) and elaborates:
//! so `ergon convert` followed by `ergon run` computes exactly what `ergon run DECK` does.

mod common;

use common::{decks_in, root, same_module};
use ergon_deck::{parse_deck, to_erg, DeckKind, DeckNorm, PrintWhat};

fn read(name: &str) -> (String, ergon_deck::Deck) {
    let text = std::fs::read_to_string(root().join("tests/decks").join(name)).unwrap();
    let r = parse_deck(&text);
    let deck = r
        .deck
        .unwrap_or_else(|| panic!("{name}: {:?}", r.diagnostics));
    (text, deck)
}

#[test]
fn every_good_deck_reads_elaborates_and_converts_back() {
    let decks = decks_in("tests/decks");
    assert!(decks.len() >= 8, "too few decks");
    for path in decks {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(ergon_deck::looks_like_deck(&text), "{name}");
        let r = parse_deck(&text);
        let errors: Vec<_> = r.diagnostics.iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{name}: {errors:?}");
        let deck = r.deck.expect("no errors, so a deck");
        if let Err(e) = ergon_model::elaborate(&deck.module, &text) {
            panic!(
                "{name} does not elaborate:\n{}",
                ergon_syntax::render(&e, &text, &name, false)
            );
        }
        let erg = to_erg(&deck, &text);
        let (back, diags) = ergon_syntax::parse(&erg);
        assert!(
            diags.is_empty(),
            "{name}: the converted model does not parse:\n{}\n{erg}",
            ergon_syntax::render(&diags, &erg, "converted.erg", false)
        );
        if let Err(e) = same_module(&back, &deck.module) {
            panic!("{name}: the converted model differs from the deck: {e}\n{erg}");
        }
        if let Err(e) = ergon_model::elaborate(&back, &erg) {
            panic!(
                "{name}: converted model does not elaborate:\n{}",
                ergon_syntax::render(&e, &erg, "converted.erg", false)
            );
        }
    }
}

#[test]
fn thesis_sample_2_is_read_as_the_thesis_says() {
    let (text, deck) = read("thesis2.deck");
    assert_eq!(deck.kind, DeckKind::Dissipative);
    assert_eq!(deck.title, "PENDULUM WITH DAMPING AND A SPRING");
    assert_eq!((deck.t0, deck.t1, deck.print_interval), (0.0, 4.0, 0.01));
    assert_eq!(
        (deck.nmax, deck.algorithm, deck.error_printout),
        (100, 1, 0)
    );
    assert_eq!((deck.norm, deck.emax), (DeckNorm::Rel, 0.001));
    assert_eq!(deck.renamed, [("L".to_string(), "L_".to_string())]);
    let whats: Vec<&PrintWhat> = deck.print_list.iter().map(|p| &p.what).collect();
    assert_eq!(
        whats,
        [
            &PrintWhat::Time,
            &PrintWhat::Position("Q1".into()),
            &PrintWhat::Velocity("Q1".into())
        ]
    );
    // The same model written by hand in `.erg`.
    let want = "title \"PENDULUM WITH DAMPING AND A SPRING\"\n\
        param M1 = 1.0\nparam K1 = 1.0\nparam C1 = .23\nparam L_ = 1.0\nparam G = 32.4\n\
        coord Q1 = 1.57, Q1' = -.0001\n\
        T = .5*M1*(L_*Q1')**2\n\
        V = .5*K1*(.5*L_*sin(Q1))**2-M1*G*L_*cos(Q1)\n\
        D = .5*C1*(.5*L_*Q1')**2\n\
        F(Q1) = 0.0\n\
        sim start = 0.0, stop = 4.0, print = .01, method = leans1, error = rel, rtol = .001, nmax = 100\n\
        output Q1, DQ1DT = Q1'\n";
    let (module, diags) = ergon_syntax::parse(want);
    assert!(diags.is_empty());
    same_module(&deck.module, &module).unwrap();
    // Spans point into the deck: the kinetic energy's `L` is on card 2.
    let ergon_syntax::StmtKind::Energy { value, .. } = &deck.module.stmts[7].kind else {
        panic!("statement 8 is T");
    };
    assert_eq!(&text[value.span.range()], ".5*M1*(L*DQ1DT)**2");
    assert_eq!(ergon_syntax::line_col(&text, value.span.start), (2, 1));
}

#[test]
fn blanks_case_and_several_cards_read_as_one_statement() {
    let (text, deck) = read("multicard.deck");
    let sexprs: Vec<String> = deck
        .module
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            ergon_syntax::StmtKind::Energy { kind, value } => {
                Some(format!("{} {}", kind.letter(), value.sexpr()))
            }
            _ => None,
        })
        .collect();
    assert_eq!(
        sexprs,
        [
            "T (+ (* (* .5 M1) (^ Q1' 2)) (* (* .5 M2) (^ Q2' 2)))",
            "V (+ (+ (* (* .5 K1) (^ Q1 2)) (* (* .5 K2) (^ (- Q2 Q1) 2))) (* (* .5 K3) (^ Q2 2)))",
            "D (* (* .5 C1) (^ (- Q2' Q1') 2))",
        ]
    );
    // The potential energy spans cards 5 to 8 of the deck.
    let v = deck.module.stmts.iter().find_map(|s| match &s.kind {
        ergon_syntax::StmtKind::Energy {
            kind: ergon_syntax::EnergyKind::V,
            value,
        } => Some(value.span),
        _ => None,
    });
    let v = v.unwrap();
    assert_eq!(ergon_syntax::line_col(&text, v.start).0, 5);
    assert_eq!(ergon_syntax::line_col(&text, v.end).0, 8);
    assert_eq!(deck.print_list.len(), 4);
    assert_eq!(deck.print_list[3].name, "DQ2DT");
}

#[test]
fn conservative_deck_gives_a_lagrangian() {
    let (_, deck) = read("double_pendulum_conservative.deck");
    assert_eq!(deck.kind, DeckKind::Conservative);
    let letters: Vec<&str> = deck
        .module
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            ergon_syntax::StmtKind::Energy { kind, .. } => Some(kind.letter()),
            ergon_syntax::StmtKind::Force { .. } => Some("F"),
            _ => None,
        })
        .collect();
    assert_eq!(letters, ["L"]);
    assert_eq!((deck.algorithm, deck.emax), (7, 1e-8));
}

#[test]
fn abs_control_sets_atol() {
    let (text, deck) = read("abs_error.deck");
    assert_eq!(deck.norm, DeckNorm::Abs);
    let erg = to_erg(&deck, &text);
    assert!(
        erg.contains("error = abs, atol = 1.0E-08, nmax = 200"),
        "{erg}"
    );
    assert!(!erg.contains("rtol"), "{erg}");
}

#[test]
fn defaults_are_zero_with_warnings_and_notes() {
    let text = std::fs::read_to_string(root().join("tests/decks/defaults.deck")).unwrap();
    let r = parse_deck(&text);
    let msgs: Vec<String> = r.diagnostics.iter().map(|d| d.message.clone()).collect();
    assert_eq!(
        msgs,
        [
            "no force card for Q2: its generalized force is 0.0",
            "no initial condition for `DQ1DT`; it starts at 0",
            "no initial condition for `Q2`; it starts at 0",
            "no initial condition for `DQ2DT`; it starts at 0",
            "card 27: error print-out control 2 has no equivalent in Ergon; it is ignored",
        ]
    );
    let deck = r.deck.unwrap();
    assert_eq!(
        deck.defaulted,
        [
            ("Q1".to_string(), 1),
            ("Q2".to_string(), 0),
            ("Q2".to_string(), 1)
        ]
    );
    let erg = to_erg(&deck, &text);
    assert!(
        erg.contains("coord Q2 = 0.0, Q2' = 0.0   # no card for Q2, Q2': 0 by default"),
        "{erg}"
    );
    assert!(
        erg.contains("# No force card for Q2: its generalized force is 0."),
        "{erg}"
    );
}

#[test]
fn thesis_sample_1_conversion_text() {
    let (text, deck) = read("thesis1.deck");
    let erg = to_erg(&deck, &text);
    for line in [
        "title \"TWO D.O.F. SYSTEM WITH DAMPING AND FRICTION\"",
        "coord Q2 = +1.0, Q2' = .00001",
        "#   .5*C1*DQ1DT**2+.5*C2*(DQ2DT-DQ1DT)**2",
        "D = .5*C1*Q1'^2 + .5*C2*(Q2' - Q1')^2",
        "F(Q2) = -.01*sign(1.0, Q2')",
        "sim start = 0.0, stop = 5.0, print = 0.1, method = leans1, error = rel, rtol = .0001, nmax = 100",
        "output Q1, DQ1DT = Q1', Q2, DQ2DT = Q2'",
    ] {
        assert!(erg.lines().any(|l| l == line), "missing {line:?} in\n{erg}");
    }
}

#[test]
fn line_endings_case_and_blank_cards_do_not_matter() {
    let (text, deck) = read("thesis1.deck");
    let variants = [
        text.replace('\n', "\r\n"),
        text.to_lowercase(),
        format!("\n\n{}", text.replace('\n', "\n   \n")),
        text.replace("=", " = ").replace('*', " * "),
    ];
    for v in variants {
        let r = parse_deck(&v);
        let other = r.deck.unwrap_or_else(|| panic!("{:?}", r.diagnostics));
        // The title keeps its case; everything else reads the same.
        let mut m = other.module.clone();
        m.stmts[0] = deck.module.stmts[0].clone();
        same_module(&m, &deck.module).unwrap();
    }
}

#[test]
fn spans_point_at_the_cards() {
    let (text, deck) = read("three_link.deck");
    // Each coordinate is declared where it is first used: Q3 in the kinetic energy on card 4.
    let coords: Vec<(String, usize)> = deck
        .module
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            ergon_syntax::StmtKind::Coord(items) => Some((
                items[0].name.name.clone(),
                ergon_syntax::line_col(&text, items[0].name.span.start).0,
            )),
            _ => None,
        })
        .collect();
    assert_eq!(
        coords,
        [
            ("Q1".to_string(), 2),
            ("Q2".to_string(), 3),
            ("Q3".to_string(), 4)
        ]
    );
    let forces: Vec<&str> = deck
        .module
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            ergon_syntax::StmtKind::Force { .. } => Some(&text[s.head_span.range()]),
            _ => None,
        })
        .collect();
    assert_eq!(forces, ["F(Q1)", "F(Q2)", "F(Q3)"]);
}
