//! Plots: PNG and SVG files are real figures; bad input is an error, not a panic.

mod common;

use std::path::Path;

use common::temp_dir;
use ergon_output::{plot, plot_panels, OutputError, Panel, PlotOptions, Table};

fn sine_cosine() -> Table {
    let mut t = Table::new("sine and cosine", ["t", "sin", "cos"]);
    for i in 0..=200 {
        let x = f64::from(i) * std::f64::consts::TAU / 200.0;
        t.push(&[x, x.sin(), x.cos()]);
    }
    t
}

fn options() -> PlotOptions {
    PlotOptions {
        title: "sine and cosine".into(),
        x_label: "t [s]".into(),
        y_label: "value".into(),
        width: 640,
        height: 480,
        ..PlotOptions::default()
    }
}

/// Decode an RGB(A) PNG into (width, height, pixels as RGB triples).
fn decode(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(
        channels >= 3,
        "colour PNG expected, got {:?}",
        info.color_type
    );
    let pixels = buf[..info.buffer_size()]
        .chunks(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, pixels)
}

#[test]
fn png_is_a_real_figure() {
    let dir = temp_dir("plot-png");
    let path = dir.join("waves.png");
    plot(&path, &sine_cosine(), &[1, 2], &options()).unwrap();
    let (w, h, px) = decode(&path);
    assert_eq!((w, h), (640, 480));
    let count = |f: &dyn Fn(&[u8; 3]) -> bool| px.iter().filter(|p| f(p)).count();
    let white = count(&|p| *p == [255, 255, 255]);
    let black = count(&|p| p.iter().all(|&c| c < 60));
    let blue = count(&|p| *p == [31, 119, 180]);
    let red = count(&|p| *p == [214, 39, 40]);
    let total = px.len();
    // Mostly white background, with axes and text in black and both curves in their colours.
    assert!(white > total / 2, "white {white} of {total}");
    assert!(black > 1500, "black {black}");
    assert!(blue > 500 && red > 300, "blue {blue}, red {red}");
    // The corners are background.
    assert_eq!(px[0], [255, 255, 255]);
    assert_eq!(px[total - 1], [255, 255, 255]);
    // sin(0) = 0 lies mid-height at the left edge of the plot: the blue curve starts there.
    let blue_rows: Vec<usize> = (0..h as usize)
        .filter(|&y| (0..w as usize / 4).any(|x| px[y * w as usize + x] == [31, 119, 180]))
        .collect();
    assert!(!blue_rows.is_empty());
}

#[test]
fn svg_contains_legend_title_and_labels() {
    let dir = temp_dir("plot-svg");
    let path = dir.join("waves.SVG");
    plot(&path, &sine_cosine(), &[1, 2], &options()).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.len() > 5000, "{} bytes", svg.len());
    for text in ["\nsin\n", "\ncos\n", "sine and cosine", "t [s]", "value"] {
        assert!(svg.contains(text), "missing {text:?}");
    }
    assert!(svg.contains("<polyline") || svg.contains("<path"));
}

#[test]
fn unsupported_extension_and_bad_tables_are_errors() {
    let dir = temp_dir("plot-errors");
    let t = sine_cosine();
    for name in ["waves.pdf", "waves"] {
        let path = dir.join(name);
        assert!(matches!(
            plot(&path, &t, &[1], &options()),
            Err(OutputError::UnsupportedExtension(_))
        ));
        assert!(!path.exists());
    }
    let png = dir.join("x.png");
    let empty = Table::new("empty", ["t", "x"]);
    assert!(matches!(
        plot(&png, &empty, &[1], &options()),
        Err(OutputError::EmptyTable(_))
    ));
    assert!(matches!(
        plot(&png, &t, &[], &options()),
        Err(OutputError::NoColumns)
    ));
    assert!(matches!(
        plot(&png, &t, &[3], &options()),
        Err(OutputError::ColumnOutOfRange { index: 3, count: 3 })
    ));
    let huge = PlotOptions {
        width: 100_000,
        ..options()
    };
    assert!(matches!(
        plot(&png, &t, &[1], &huge),
        Err(OutputError::Plot(_))
    ));
    let missing_dir = dir.join("nope").join("x.png");
    assert!(plot(&missing_dir, &t, &[1], &options()).is_err());
}

#[test]
fn nan_constant_and_single_row_columns_still_plot() {
    let dir = temp_dir("plot-degenerate");
    let mut t = Table::new("odd", ["t", "gappy", "const", "nan"]);
    for i in 0..50 {
        let x = f64::from(i);
        let gappy = if i % 7 == 3 { f64::NAN } else { x * x };
        t.push(&[x, gappy, 2.5, f64::NAN]);
    }
    let path = dir.join("odd.png");
    plot(&path, &t, &[1, 2, 3], &options()).unwrap();
    let (_, _, px) = decode(&path);
    assert!(px.contains(&[31, 119, 180]));
    let constant = dir.join("const.png");
    plot(&constant, &t, &[2], &options()).unwrap();
    let (_, _, px) = decode(&constant);
    assert!(px.contains(&[31, 119, 180]), "the constant line is drawn");

    for (width, height) in [(120, 120), (2400, 1800)] {
        let sized = PlotOptions {
            width,
            height,
            ..options()
        };
        let path = dir.join(format!("{width}x{height}.png"));
        plot(&path, &sine_cosine(), &[1, 2], &sized).unwrap();
        assert_eq!(decode(&path).0, width);
    }

    // Extreme magnitudes and a log axis with nothing positive on it.
    let mut wild = Table::new("wild", ["t", "huge", "tiny", "negative"]);
    for i in 0..20 {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        wild.push(&[
            f64::from(i),
            sign * f64::MAX,
            5e-324 * f64::from(i % 3),
            -1.0,
        ]);
    }
    plot(&dir.join("huge.png"), &wild, &[1], &options()).unwrap();
    plot(&dir.join("tiny.png"), &wild, &[2], &options()).unwrap();
    let log = PlotOptions {
        log_y: true,
        ..options()
    };
    plot(&dir.join("negative-log.png"), &wild, &[3], &log).unwrap();

    let mut one = Table::new("one", ["t", "x"]);
    one.push(&[0.0, 1.0]);
    plot(&dir.join("one.svg"), &one, &[1], &options()).unwrap();
}

#[test]
fn panels_share_x_and_log_axes_work() {
    let dir = temp_dir("plot-panels");
    let t = sine_cosine();
    let panels = [
        Panel {
            columns: vec![1],
            y_label: "sin".into(),
            log_y: false,
        },
        Panel {
            columns: vec![2],
            y_label: "cos".into(),
            log_y: false,
        },
        Panel {
            columns: vec![1, 2],
            y_label: "both".into(),
            log_y: true,
        },
    ];
    let tall = PlotOptions {
        height: 900,
        log_x: true,
        ..options()
    };
    let path = dir.join("panels.png");
    plot_panels(&path, &t, &panels, &tall).unwrap();
    let (w, h, px) = decode(&path);
    assert_eq!((w, h), (640, 900));
    // Each third of the figure has a curve in it.
    for k in 0..3 {
        let band = &px[(k * h as usize / 3) * w as usize..((k + 1) * h as usize / 3) * w as usize];
        assert!(band.contains(&[31, 119, 180]), "panel band {k}");
    }
    let svg = dir.join("panels.svg");
    plot_panels(&svg, &t, &panels, &tall).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("both"));

    let small = PlotOptions {
        height: 150,
        ..options()
    };
    assert!(matches!(
        plot_panels(&dir.join("small.png"), &t, &panels, &small),
        Err(OutputError::Plot(_))
    ));
    assert!(matches!(
        plot_panels(&dir.join("none.png"), &t, &[], &options()),
        Err(OutputError::NoColumns)
    ));
}
