//! Where everything of a figure was drawn, in pixels: what the layout rules are checked
//! against (no text outside the image, legends clear of the data, enough tick labels).

/// A pixel rectangle, `x0..x1` by `y0..y1` (y down, as in the image).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// Left edge.
    pub x0: i32,
    /// Top edge.
    pub y0: i32,
    /// Right edge (exclusive).
    pub x1: i32,
    /// Bottom edge (exclusive).
    pub y1: i32,
}

impl Rect {
    /// The rectangle of `w` by `h` pixels with top-left corner `(x, y)`.
    pub fn at(x: i32, y: i32, w: i32, h: i32) -> Rect {
        Rect {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }

    /// Whether the two rectangles share a pixel.
    pub fn overlaps(&self, other: &Rect) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }

    /// Whether `other` lies inside this one.
    pub fn contains(&self, other: &Rect) -> bool {
        self.x0 <= other.x0 && other.x1 <= self.x1 && self.y0 <= other.y0 && other.y1 <= self.y1
    }

    /// Width in pixels.
    pub fn width(&self) -> i32 {
        self.x1 - self.x0
    }

    /// Height in pixels.
    pub fn height(&self) -> i32 {
        self.y1 - self.y0
    }
}

/// One piece of text and the box it was drawn in.
#[derive(Clone, Debug, PartialEq)]
pub struct TextBox {
    /// The text as drawn (after any shortening to fit).
    pub text: String,
    /// Its box in the image.
    pub rect: Rect,
}

/// One panel of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelGeometry {
    /// The plot area inside the frame.
    pub plot: Rect,
    /// The bounding box of each curve's drawn points (none for a curve with no point).
    pub data: Vec<Rect>,
    /// The legend's box.
    pub legend: Rect,
    /// The y tick labels, bottom to top.
    pub y_ticks: Vec<String>,
    /// The factor or offset written beside the y axis, if any.
    pub y_note: String,
}

/// Where a figure's parts were drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureGeometry {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Every piece of text: title lines, tick labels, axis labels, notes, legend entries.
    pub texts: Vec<TextBox>,
    /// The panels, top to bottom.
    pub panels: Vec<PanelGeometry>,
    /// The x tick labels of the bottom panel, left to right.
    pub x_ticks: Vec<String>,
}

impl FigureGeometry {
    /// The layout rules every figure keeps, as a list of what is broken (empty when all
    /// hold): every text inside the image, no two texts overlapping, each legend clear of
    /// every curve's bounding box, and at least three distinct tick labels on every axis.
    pub fn violations(&self) -> Vec<String> {
        let mut out = Vec::new();
        let image = Rect::at(0, 0, self.width as i32, self.height as i32);
        for t in &self.texts {
            if !image.contains(&t.rect) {
                out.push(format!(
                    "text {:?} at {:?} leaves the image",
                    t.text, t.rect
                ));
            }
        }
        for (i, a) in self.texts.iter().enumerate() {
            for b in &self.texts[i + 1..] {
                if a.rect.overlaps(&b.rect) {
                    out.push(format!("texts {:?} and {:?} overlap", a.text, b.text));
                }
            }
        }
        for (k, p) in self.panels.iter().enumerate() {
            if !image.contains(&p.legend) {
                out.push(format!("the legend of panel {k} leaves the image"));
            }
            for d in &p.data {
                if p.legend.overlaps(d) {
                    out.push(format!("the legend of panel {k} covers a curve"));
                }
            }
            for t in &self.texts {
                if p.plot.overlaps(&t.rect) {
                    out.push(format!("text {:?} is inside the plot area {k}", t.text));
                }
            }
            check_ticks(&mut out, &format!("panel {k} y"), &p.y_ticks);
        }
        check_ticks(&mut out, "x", &self.x_ticks);
        out
    }
}

fn check_ticks(out: &mut Vec<String>, what: &str, ticks: &[String]) {
    if ticks.len() < 3 {
        out.push(format!(
            "the {what} axis has {} tick labels: {ticks:?}",
            ticks.len()
        ));
    }
    if ticks.windows(2).any(|w| w[0] == w[1]) {
        out.push(format!("the {what} axis repeats a tick label: {ticks:?}"));
    }
}
