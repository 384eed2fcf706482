//! The look of a report figure: embedded font, sizes, colours and dash patterns.

use std::sync::OnceLock;

use plotters::style::{FontStyle, RGBColor};

use crate::OutputError;

/// DejaVu Sans, embedded so that PNG text renders on a machine with no fontconfig and no
/// fonts installed (plotters' default font path needs both).
static FONT: &[u8] = include_bytes!("../../fonts/DejaVuSans.ttf");

/// The family name the font is registered under; plotters' `FontFamily::SansSerif` looks it up.
pub(crate) const FAMILY: &str = "sans-serif";

/// Register the embedded font with plotters once per process.
pub(crate) fn ensure_font() -> Result<(), OutputError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(OutputError::Plot(
            "the embedded font could not be loaded".into(),
        ))
    }
}

/// Line colours, chosen to stay distinct from each other on white and in greyscale print
/// (the Tableau 10 palette, reordered so that the first three differ most).
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Dash patterns in units of the line width; the first is solid. Their count is prime to the
/// palette's so that colour and pattern together repeat only after 30 series.
pub(crate) const DASHES: [Option<(u32, u32)>; 3] = [None, Some((6, 3)), Some((2, 2))];

/// Colour and dash pattern of series `i` of a panel.
pub(crate) fn series_style(i: usize) -> (RGBColor, Option<(u32, u32)>) {
    (PALETTE[i % PALETTE.len()], DASHES[i % DASHES.len()])
}

/// Grid at labelled ticks.
pub(crate) const GRID_BOLD: RGBColor = RGBColor(210, 210, 210);
/// Grid between labelled ticks.
pub(crate) const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);

/// Sizes in pixels, all derived from the figure size so that a larger figure is the same
/// figure, not smaller print.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Metrics {
    /// Tick labels, axis labels and legend.
    pub font: f64,
    /// The title.
    pub title: f64,
    /// Series lines.
    pub line: u32,
}

impl Metrics {
    pub fn for_size(width: u32, height: u32) -> Metrics {
        let font = (f64::from(width.min(height)) / 34.0).clamp(10.0, 32.0);
        Metrics {
            font,
            title: font * 1.3,
            line: ((font / 7.5).round() as u32).max(1),
        }
    }

    /// `f` times the font size, in whole pixels.
    pub fn em(&self, f: f64) -> u32 {
        (self.font * f).round() as u32
    }
}
