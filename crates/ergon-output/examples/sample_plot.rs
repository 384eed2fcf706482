//! Writes sample figures for looking at: `cargo run -p ergon-output --example sample_plot`.
//! Files go to /tmp/ergon-plot-sample.png, /tmp/ergon-plot-panels.png and
//! /tmp/ergon-plot-bode.png (and `.svg` for the first).

use std::path::Path;

use ergon_output::{plot, plot_panels, OutputError, Panel, PlotOptions, Table};

fn main() -> Result<(), OutputError> {
    let mut t = Table::new("Pendulum with damping and a spring", ["t", "q", "q'", "E"]);
    for i in 0..=400 {
        let time = f64::from(i) * 0.01;
        let decay = (-0.4 * time).exp();
        let q = 1.57 * decay * (3.0 * time).cos();
        let qd = -1.57 * decay * (0.4 * (3.0 * time).cos() + 3.0 * (3.0 * time).sin());
        t.push(&[time, q, qd, 0.5 * qd * qd - 2.0 * q.cos()]);
    }
    let opts = PlotOptions {
        title: t.title.clone(),
        x_label: "t [s]".into(),
        y_label: "q, q', E".into(),
        ..PlotOptions::default()
    };
    plot(
        Path::new("/tmp/ergon-plot-sample.png"),
        &t,
        &[1, 2, 3],
        &opts,
    )?;
    plot(
        Path::new("/tmp/ergon-plot-sample.svg"),
        &t,
        &[1, 2, 3],
        &opts,
    )?;

    let panels: Vec<Panel> = [(1, "q [rad]"), (2, "q' [rad/s]"), (3, "E")]
        .iter()
        .map(|&(c, label)| Panel {
            columns: vec![c],
            y_label: label.into(),
            log_y: false,
        })
        .collect();
    let tall = PlotOptions {
        height: 900,
        ..opts.clone()
    };
    plot_panels(Path::new("/tmp/ergon-plot-panels.png"), &t, &panels, &tall)?;

    // A second-order low-pass: |H| and phase over log frequency.
    let mut bode = Table::new("Bode", ["w", "|H|", "phase"]);
    for i in 0..=300 {
        let w = 10f64.powf(-2.0 + f64::from(i) * 0.01);
        let (re, im) = (1.0 - w * w, 0.2 * w);
        bode.push(&[w, 1.0 / re.hypot(im), -im.atan2(re).to_degrees()]);
    }
    let bode_panels = [
        Panel {
            columns: vec![1],
            y_label: "|H|".into(),
            log_y: true,
        },
        Panel {
            columns: vec![2],
            y_label: "phase [deg]".into(),
            log_y: false,
        },
    ];
    let bode_opts = PlotOptions {
        title: "Second-order low-pass, damping 0.1".into(),
        x_label: "ω [rad/s]".into(),
        log_x: true,
        ..PlotOptions::default()
    };
    plot_panels(
        Path::new("/tmp/ergon-plot-bode.png"),
        &bode,
        &bode_panels,
        &bode_opts,
    )
}
