//! Drawing one panel at a place the layout chose: grid, curves, frame, ticks and labels, and
//! the legend beside the plot area (never over the data), for any backend and any mix of
//! linear and log axes. Every text drawn is recorded with its box.

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::ranged1d::AsRangedCoord;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::Axis;
use super::geometry::{PanelGeometry, Rect, TextBox};
use super::plot_err;
use super::style::{self, series_style, Metrics, GRID_BOLD, GRID_LIGHT};
use super::Mark;
use crate::OutputError;

/// One curve, already cut at unplottable values.
pub(crate) struct SeriesData {
    pub name: String,
    pub segments: Vec<Vec<(f64, f64)>>,
}

/// One panel, resolved.
pub(crate) struct PanelPlan {
    pub y: Axis,
    pub y_label: String,
    /// The y label as drawn: its lines (read upwards, the first at the left) and font size.
    pub y_label_lines: Vec<String>,
    pub y_label_font: f64,
    /// The bottom panel carries the x tick numbers and the x label.
    pub bottom: bool,
    pub series: Vec<SeriesData>,
}

/// Where one panel goes and the fonts it uses.
pub(crate) struct Place {
    pub metrics: Metrics,
    /// The plot area.
    pub plot: Rect,
    /// Left edge of the y label column.
    pub y_label_x: i32,
    /// Left edge of the legend.
    pub legend_x: i32,
    /// Legend font size.
    pub legend_font: f64,
    /// Legend entries, shortened to fit.
    pub legend_names: Vec<String>,
}

/// Records texts as they are drawn.
pub(crate) struct Texts<'a, DB: DrawingBackend> {
    pub root: &'a DrawingArea<DB, Shift>,
    pub boxes: Vec<TextBox>,
}

impl<DB: DrawingBackend> Texts<'_, DB> {
    /// The size of `text` at `size` pixels.
    pub fn size(&self, text: &str, size: f64) -> Result<(i32, i32), OutputError> {
        let font = (style::FAMILY, size).into_font();
        let (w, h) = self
            .root
            .estimate_text_size(text, &font.into())
            .map_err(plot_err)?;
        Ok((w as i32, h as i32))
    }

    /// Draw `text` with its top-left corner at `(x, y)`; `rotated` turns it to read upwards,
    /// `(x, y)` still its box's top-left corner.
    pub fn draw(
        &mut self,
        text: &str,
        size: f64,
        (x, y): (i32, i32),
        rotated: bool,
    ) -> Result<Rect, OutputError> {
        if text.is_empty() {
            return Ok(Rect::at(x, y, 0, 0));
        }
        let (w, h) = self.size(text, size)?;
        let font = (style::FAMILY, size).into_font().color(&BLACK);
        let rect = if rotated {
            let r = Rect::at(x, y, h, w);
            let style = font
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Center, VPos::Center));
            self.root
                .draw_text(text, &style, ((r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2))
                .map_err(plot_err)?;
            r
        } else {
            let style = font.pos(Pos::new(HPos::Left, VPos::Top));
            self.root
                .draw_text(text, &style, (x, y))
                .map_err(plot_err)?;
            Rect::at(x, y, w, h)
        };
        self.boxes.push(TextBox {
            text: text.to_string(),
            rect,
        });
        Ok(rect)
    }
}

/// Pixel position of `v` along an axis drawn from `start` over `len` pixels.
pub(crate) fn to_px(axis: &Axis, v: f64, start: i32, len: i32) -> i32 {
    let f = if axis.log {
        (v.log10() - axis.lo.log10()) / (axis.hi.log10() - axis.lo.log10())
    } else {
        (v - axis.lo) / (axis.hi - axis.lo)
    };
    start + (f * f64::from(len)).round() as i32
}

/// Draw `plan` at `place` with the shared x axis `x`; returns where its parts went.
pub(crate) fn draw_panel<DB: DrawingBackend>(
    texts: &mut Texts<DB>,
    x: &Axis,
    plan: &PanelPlan,
    x_label: &str,
    mark: Option<&Mark>,
    place: &Place,
) -> Result<PanelGeometry, OutputError> {
    let p = place.plot;
    let root = texts.root;
    let area = root
        .clone()
        .shrink((p.x0, p.y0), (p.width() as u32, p.height() as u32));
    // plotters types a chart by its coordinates, so each mix of scales is its own instance.
    let (xr, yr) = (x.lo..x.hi, plan.y.lo..plan.y.hi);
    let data = match (x.log, plan.y.log) {
        (false, false) => curves(&area, xr, yr, x, plan, mark, place),
        (true, false) => curves(&area, xr.log_scale(), yr, x, plan, mark, place),
        (false, true) => curves(&area, xr, yr.log_scale(), x, plan, mark, place),
        (true, true) => curves(&area, xr.log_scale(), yr.log_scale(), x, plan, mark, place),
    }?;
    root.draw(&Rectangle::new(
        [(p.x0, p.y0), (p.x1, p.y1)],
        BLACK.stroke_width(1),
    ))
    .map_err(plot_err)?;
    let m = &place.metrics;
    let tick = m.em(0.35) as i32;
    let pad = m.em(0.3) as i32;
    // y ticks and labels, right-aligned against the ticks.
    let mut y_ticks = Vec::new();
    for &v in &plan.y.ticks {
        let py = to_px(&plan.y, v, p.y1, -p.height());
        root.draw(&PathElement::new([(p.x0 - tick, py), (p.x0, py)], BLACK))
            .map_err(plot_err)?;
        let label = plan.y.label(v);
        let (w, h) = texts.size(&label, m.font)?;
        texts.draw(&label, m.font, (p.x0 - tick - pad - w, py - h / 2), false)?;
        y_ticks.push(label);
    }
    let y_note = plan.y.note();
    if !y_note.is_empty() {
        let (_, h) = texts.size(&y_note, m.font)?;
        texts.draw(&y_note, m.font, (p.x0, p.y0 - h - pad), false)?;
    }
    let mut lx = place.y_label_x;
    for line in &plan.y_label_lines {
        let (w, h) = texts.size(line, plan.y_label_font)?;
        let y = p.y0 + (p.height() - w).max(0) / 2;
        texts.draw(line, plan.y_label_font, (lx, y), true)?;
        lx += h;
    }
    for &v in &x.ticks {
        let px = to_px(x, v, p.x0, p.width());
        root.draw(&PathElement::new([(px, p.y1), (px, p.y1 + tick)], BLACK))
            .map_err(plot_err)?;
    }
    if plan.bottom {
        let mut bottom = p.y1 + tick + pad;
        for &v in &x.ticks {
            let label = x.label(v);
            let (w, h) = texts.size(&label, m.font)?;
            let px = to_px(x, v, p.x0, p.width());
            texts.draw(&label, m.font, (px - w / 2, p.y1 + tick + pad), false)?;
            bottom = bottom.max(p.y1 + tick + pad + h);
        }
        let x_note = x.note();
        let (nw, _) = texts.size(&x_note, m.font)?;
        if !x_note.is_empty() {
            texts.draw(&x_note, m.font, (p.x1 - nw, bottom + pad), false)?;
        }
        if !x_label.is_empty() {
            let (w, _) = texts.size(x_label, m.font)?;
            let cx = p.x0 + (p.width() - w) / 2;
            texts.draw(x_label, m.font, (cx, bottom + pad), false)?;
        }
    }
    let legend = legend(texts, mark, place)?;
    Ok(PanelGeometry {
        plot: p,
        data,
        legend,
        y_ticks,
        y_note,
    })
}

/// The legend beside the plot area, one entry per curve (and the mark), framed.
fn legend<DB: DrawingBackend>(
    texts: &mut Texts<DB>,
    mark: Option<&Mark>,
    place: &Place,
) -> Result<Rect, OutputError> {
    let m = &place.metrics;
    let size = place.legend_font;
    let line_h = (size * 1.35).round() as i32;
    let swatch = (size * 2.2).round() as i32;
    let pad = (size * 0.4).round() as i32;
    let (x0, y0) = (place.legend_x, place.plot.y0);
    let mut width = 0;
    let mut y = y0 + pad;
    // The mark's entry, shortened like the others, comes last.
    let curves = place.legend_names.len() - usize::from(mark.is_some());
    let entries = place
        .legend_names
        .iter()
        .enumerate()
        .map(|(i, name)| (name.as_str(), (i < curves).then_some(i)));
    for (name, i) in entries {
        let mid = y + line_h / 2;
        let (colour, dash) = match i {
            Some(i) => series_style(i),
            None => (RGBColor(0, 0, 0), Some((4, 3))),
        };
        let stroke = colour.stroke_width(m.line);
        let (a, b) = (x0 + pad, x0 + pad + swatch);
        match dash {
            None => texts
                .root
                .draw(&PathElement::new([(a, mid), (b, mid)], stroke)),
            Some((on, off)) => texts.root.draw(&DashedPathElement::new(
                [(a, mid), (b, mid)],
                on * m.line,
                off * m.line,
                stroke,
            )),
        }
        .map_err(plot_err)?;
        let (w, h) = texts.size(name, size)?;
        texts.draw(name, size, (b + pad, mid - h / 2), false)?;
        width = width.max(swatch + 3 * pad + w);
        y += line_h;
    }
    let rect = Rect::at(x0, y0, width + pad, y - y0 + pad);
    texts
        .root
        .draw(&Rectangle::new(
            [(rect.x0, rect.y0), (rect.x1, rect.y1)],
            GRID_BOLD.stroke_width(1),
        ))
        .map_err(plot_err)?;
    Ok(rect)
}

/// Grid, curves and mark inside the plot area; returns each curve's pixel bounding box.
fn curves<DB, XS, YS>(
    area: &DrawingArea<DB, Shift>,
    xs: XS,
    ys: YS,
    x: &Axis,
    plan: &PanelPlan,
    mark: Option<&Mark>,
    place: &Place,
) -> Result<Vec<Rect>, OutputError>
where
    DB: DrawingBackend,
    XS: AsRangedCoord<Value = f64>,
    YS: AsRangedCoord<Value = f64>,
{
    let mut chart = ChartBuilder::on(area)
        .build_cartesian_2d(xs, ys)
        .map_err(plot_err)?;
    let (ylo, yhi) = (plan.y.lo, plan.y.hi);
    let (xlo, xhi) = (x.lo, x.hi);
    for (values, colour) in [(&x.minor, GRID_LIGHT), (&x.ticks, GRID_BOLD)] {
        for &v in values {
            chart
                .draw_series(LineSeries::new([(v, ylo), (v, yhi)], colour))
                .map_err(plot_err)?;
        }
    }
    for (values, colour) in [(&plan.y.minor, GRID_LIGHT), (&plan.y.ticks, GRID_BOLD)] {
        for &v in values {
            chart
                .draw_series(LineSeries::new([(xlo, v), (xhi, v)], colour))
                .map_err(plot_err)?;
        }
    }
    let m = &place.metrics;
    let width = m.line;
    let p = place.plot;
    let mut boxes = Vec::new();
    for (i, series) in plan.series.iter().enumerate() {
        let (colour, dash) = series_style(i);
        let line = colour.stroke_width(width);
        for seg in &series.segments {
            match dash {
                None => chart.draw_series(LineSeries::new(seg.iter().copied(), line)),
                Some((on, off)) => chart.draw_series(DashedLineSeries::new(
                    seg.iter().copied(),
                    on * width,
                    off * width,
                    line,
                )),
            }
            .map_err(plot_err)?;
        }
        let mut b: Option<Rect> = None;
        for &(vx, vy) in series.segments.iter().flatten() {
            let (px, py) = (
                to_px(x, vx, p.x0, p.width()),
                to_px(&plan.y, vy, p.y1, -p.height()),
            );
            let w = width as i32;
            let r = Rect::at(px - w, py - w, 2 * w + 1, 2 * w + 1);
            b = Some(match b {
                None => r,
                Some(o) => Rect {
                    x0: o.x0.min(r.x0),
                    y0: o.y0.min(r.y0),
                    x1: o.x1.max(r.x1),
                    y1: o.y1.max(r.y1),
                },
            });
        }
        boxes.extend(b);
    }
    if let Some(mark) = mark {
        // Black and dashed: no curve is drawn so (the series cycle through colours).
        let pen = BLACK.stroke_width(width.max(2));
        let (on, off) = (4 * width.max(2), 3 * width.max(2));
        chart
            .draw_series(DashedLineSeries::new(
                [(mark.x, ylo), (mark.x, yhi)],
                on,
                off,
                pen,
            ))
            .map_err(plot_err)?;
    }
    Ok(boxes)
}
