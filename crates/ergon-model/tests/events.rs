//! Elaboration of `when` statements: one event per loop element, switching quantities,
//! reset targets in the state vector, and messages with indices written in.

use ergon_model::{render_message, EventAction, MessagePiece, Model, ResetTarget};

fn model(src: &str) -> Model {
    let (module, d) = ergon_syntax::parse(src);
    assert!(d.is_empty(), "{d:?}");
    match ergon_model::elaborate(&module, src) {
        Ok((m, _)) => m,
        Err(d) => panic!("{}", ergon_syntax::render(&d, src, "test.erg", false)),
    }
}

#[test]
fn a_looped_stop_gives_one_event_per_element_with_the_index_written_in() {
    let m = model(
        "param smax = 2
coord s[1..3] = 0, s[1..3]' = 0
T = 1/2*sum(s[i]'^2 for i in 1..3)
when s[i] > smax for i in 2..3: stop \"actuator {i} at {s[i]:.2} (limit {smax})\"
",
    );
    assert_eq!(m.events.len(), 2);
    let e = &m.events[1];
    assert_eq!(m.pool.display(e.guard).to_string(), "s[3] - smax");
    let EventAction::Stop(pieces) = &e.action else {
        panic!("not a stop")
    };
    assert_eq!(pieces.len(), 5);
    assert_eq!(pieces[0], MessagePiece::Text("actuator 3 at ".into()));
    assert_eq!(
        render_message(pieces, &[2.004, 2.0]),
        "actuator 3 at 2.00 (limit 2)"
    );
}

#[test]
fn compound_conditions_have_continuous_switching_quantities() {
    let m = model(
        "param e = 0.5
coord x = 1, x' = 0
state p = 0 : p' = x
T = 1/2*x'^2
when x < 0 and not x' > 0: set x' = -e*x', p = p + 1
",
    );
    let e = &m.events[0];
    assert_eq!(m.pool.display(e.guard).to_string(), "min(-x, -x')");
    let EventAction::Set(resets) = &e.action else {
        panic!("not a set")
    };
    let targets: Vec<(ResetTarget, usize)> = resets
        .iter()
        .map(|r| (r.target, r.target.index(1)))
        .collect();
    assert_eq!(
        targets,
        [(ResetTarget::Velocity(0), 1), (ResetTarget::State(0), 2)]
    );
    assert_eq!(m.pool.display(resets[1].value).to_string(), "p + 1");
}

#[test]
fn a_parameter_used_only_by_an_event_is_not_reported_unused() {
    let src = "param xmax = 1
coord x = 0, x' = 1
T = 1/2*x'^2
when x > xmax: stop \"done\"
";
    let (module, _) = ergon_syntax::parse(src);
    let (_, warnings) = ergon_model::elaborate(&module, src).expect("elaborates");
    assert!(warnings.is_empty(), "{warnings:?}");
}
