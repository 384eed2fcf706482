//! Every example's figures keep the layout rules (no text outside the image or over another,
//! legends clear of the curves, at least three distinct tick labels on every axis): with
//! `ERGON_CHECK_LAYOUT=1` the binary refuses a figure that breaks one, so each command here
//! fails if any of its figures does.

mod common;

use std::process::{Command, Output};

use common::{root, scratch, stderr};

fn checked(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ergon"))
        .args(args)
        .env("ERGON_CHECK_LAYOUT", "1")
        .current_dir(root())
        .output()
        .expect("the ergon binary runs")
}

/// The example models (`models/*.erg`, `models/thesis/*.erg`), sorted.
fn examples() -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["models", "models/thesis"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "erg") {
                out.push(format!(
                    "{dir}/{}",
                    p.file_name().unwrap().to_string_lossy()
                ));
            }
        }
    }
    out.sort();
    assert!(out.len() >= 10, "{out:?}");
    out
}

/// Examples whose run ends by a failure on purpose (exit status 2): the bouncing ball's
/// impacts accumulate (Zeno), and the run ends at their limit time.
const ENDS_EARLY: [&str; 1] = ["models/bouncing_ball.erg"];

#[test]
fn every_example_plot_keeps_the_layout_rules() {
    let dir = scratch("layout");
    for model in examples() {
        for ext in ["png", "svg"] {
            let stem = model.replace('/', "_");
            let plot = dir.join(format!("{stem}.{ext}"));
            let o = checked(&["run", &model, "-q", "--plot", plot.to_str().unwrap()]);
            let err = stderr(&o);
            if ENDS_EARLY.contains(&model.as_str()) {
                // Its figure, marked incomplete, keeps the rules all the same: the only
                // error is the simulation's (a broken figure's would be another, and the
                // exit status, the worst of the two, would not show it).
                assert_eq!(o.status.code(), Some(2), "{model} ({ext}): {err}");
                let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
                assert!(
                    errors.len() == 1 && errors[0].starts_with("error: the simulation failed"),
                    "{model} ({ext}): {err}"
                );
            } else {
                assert!(o.status.success(), "{model} ({ext}): {err}");
            }
            assert!(plot.is_file(), "{model}: no figure");
        }
    }
}

#[test]
fn a_plot_statement_and_panels_flag_choose_the_panels() {
    let dir = scratch("panels");
    let plot = dir.join("servo.svg");
    let o = checked(&[
        "run",
        "models/hydraulic_servo.erg",
        "-q",
        "--plot",
        plot.to_str().unwrap(),
        "--panels",
        "s; P1, P2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&plot).unwrap();
    let texts: Vec<&str> = svg
        .split("</text>")
        .filter_map(|t| t.rsplit('>').next())
        .map(str::trim)
        .collect();
    for name in ["s", "P1", "P2"] {
        assert!(texts.contains(&name), "{name} missing from {texts:?}");
    }
    assert!(
        !texts.contains(&"Q0"),
        "only the columns asked for are drawn"
    );
    let bad = checked(&[
        "run",
        "models/hydraulic_servo.erg",
        "-q",
        "--plot",
        plot.to_str().unwrap(),
        "--panels",
        "s; nope",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(
        stderr(&bad).contains("no output column `nope`"),
        "{}",
        stderr(&bad)
    );
}

#[test]
fn the_card_run_and_sweep_figures_keep_the_layout_rules() {
    let dir = scratch("layout-cards").join("out");
    let o = checked(&[
        "run",
        "models/ddts/active_table.erg",
        "--cards",
        "models/ddts/sample.cards",
        "-q",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let pngs = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert!(pngs > 18, "{pngs} figures");
    let sweep = scratch("layout-sweep").join("out");
    let o = checked(&[
        "sweep",
        "models/driven_oscillator.erg",
        "-o",
        sweep.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(sweep.join("bode.png").is_file());
}
