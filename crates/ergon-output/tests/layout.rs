//! The layout rules on figures made to break them: long titles and names, tiny ranges about
//! large levels, many curves, a mark, log axes, small figures; and the checker itself finds
//! what is broken.

use ergon_output::{
    layout_of, plot_panels_geometry, plot_svg, FigureGeometry, Mark, Panel, PanelGeometry,
    PlotOptions, Rect, Table, TextBox,
};

fn table(columns: &[&str], f: impl Fn(f64, usize) -> f64) -> Table {
    let mut t = Table::new("t", columns.iter().copied());
    for i in 0..200 {
        let x = f64::from(i) / 20.0;
        let row: Vec<f64> = std::iter::once(x)
            .chain((1..columns.len()).map(|c| f(x, c)))
            .collect();
        t.push(&row);
    }
    t
}

fn panel(columns: Vec<usize>, y_label: &str) -> Panel {
    Panel {
        columns,
        y_label: y_label.into(),
        log_y: false,
    }
}

fn assert_rules(g: &FigureGeometry) {
    let broken = g.violations();
    assert!(broken.is_empty(), "{broken:#?}");
    for p in &g.panels {
        assert!(
            !p.legend.overlaps(&p.plot),
            "the legend is beside the plot area"
        );
    }
}

#[test]
fn hard_figures_keep_the_rules() {
    let t = table(
        &["t", "a", "b", "c", "d", "e", "f", "g", "h"],
        |x, c| match c {
            1 => 1e-3 * x.sin(),
            2 => -26.6 + 1e-7 * x,
            3 => 1000.0 + 0.001 * x.cos(),
            4 => 3e7 * x,
            _ => (x * c as f64).sin(),
        },
    );
    let long = "a title much longer than the figure is wide, as the case titles of a card run \
                are: case 9 (OMEGAC = 31.415927): group 1, TABLE RESPONSE DATA";
    for (w, h) in [(800, 600), (400, 300), (900, 1440), (240, 600)] {
        let opts = PlotOptions {
            title: long.into(),
            width: w,
            height: h,
            mark: Some(Mark {
                x: 7.5,
                label: "failed at t = 7.5".into(),
            }),
            ..PlotOptions::default()
        };
        let panels = [
            panel(vec![1], "angles - initial values (rad)"),
            panel(vec![2], "E"),
            panel(vec![3, 4], ""),
            panel(vec![5, 6, 7, 8], "many curves"),
        ];
        let n = if h < 400 { 2 } else { 4 };
        // Drawn as PNG too, beside the other test outputs, to be looked at.
        let png =
            std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hard-{w}x{h}.png"));
        let g = plot_panels_geometry(&png, &t, &panels[..n], &opts).unwrap();
        assert_rules(&g);
        assert_eq!(
            g,
            layout_of(&t, &panels[..n], &opts).unwrap(),
            "PNG and SVG alike"
        );
        assert!(g.texts.iter().any(|t| t.text.contains("TABLE")) || w < 500);
    }
}

#[test]
fn tiny_swings_about_large_levels_are_labelled_with_an_offset() {
    let t = table(&["t", "E"], |x, _| -26.6 + 1e-7 * x);
    let g = layout_of(&t, &[panel(vec![1], "")], &PlotOptions::default()).unwrap();
    assert_rules(&g);
    let p = &g.panels[0];
    assert!(p.y_note.contains("−26.6"), "{:?}", p.y_note);
    assert!(p.y_ticks.len() >= 3, "{:?}", p.y_ticks);
}

#[test]
fn log_axes_keep_the_rules() {
    let t = table(&["f", "m", "p"], |x, c| {
        if c == 1 {
            1.0 / (1.0 + x * x)
        } else {
            -200.0 * x / 10.0
        }
    });
    let mut t2 = Table::new("bode", ["f", "m", "p"]);
    for r in &t.rows {
        t2.push(&[r[0] + 0.1, r[1], r[2]]);
    }
    let opts = PlotOptions {
        log_x: true,
        ..PlotOptions::default()
    };
    let panels = [
        Panel {
            columns: vec![1],
            y_label: "magnitude".into(),
            log_y: true,
        },
        panel(vec![2], "phase (deg)"),
    ];
    let g = layout_of(&t2, &panels, &opts).unwrap();
    assert_rules(&g);
    assert!(g.x_ticks.len() >= 3);
}

#[test]
fn the_checker_finds_what_is_broken() {
    let text = |s: &str, rect| TextBox {
        text: s.into(),
        rect,
    };
    let g = FigureGeometry {
        width: 100,
        height: 100,
        texts: vec![
            text("out", Rect::at(90, 0, 20, 10)),
            text("a", Rect::at(0, 0, 10, 10)),
            text("b", Rect::at(5, 5, 10, 10)),
            text("in", Rect::at(40, 40, 5, 5)),
        ],
        panels: vec![PanelGeometry {
            plot: Rect::at(30, 30, 50, 50),
            data: vec![Rect::at(35, 35, 20, 20)],
            legend: Rect::at(50, 50, 10, 10),
            y_ticks: vec!["0".into(), "0".into()],
            y_note: String::new(),
        }],
        x_ticks: vec!["1".into(), "2".into(), "3".into()],
    };
    let broken = g.violations().join("\n");
    for what in [
        "\"out\" at",
        "\"a\" and \"b\" overlap",
        "covers a curve",
        "\"in\" is inside",
        "has 2 tick labels",
        "repeats a tick label",
    ] {
        assert!(broken.contains(what), "{what} not found in\n{broken}");
    }
    assert!(!broken.contains("the x axis"), "{broken}");
}

/// A small figure as SVG, kept as a snapshot: a change in the drawing shows in review.
#[test]
fn small_figure_snapshot() {
    let mut t = Table::new("snapshot", ["t", "x", "E"]);
    for i in 0..9 {
        let x = f64::from(i) / 2.0;
        t.push(&[x, (x * 1.3).sin(), -26.6 + 1e-6 * x]);
    }
    let opts = PlotOptions {
        title: "Snapshot".into(),
        width: 360,
        height: 300,
        ..PlotOptions::default()
    };
    let svg = plot_svg(&t, &[panel(vec![1], "x (m)"), panel(vec![2], "")], &opts).unwrap();
    insta::assert_snapshot!(svg);
}
