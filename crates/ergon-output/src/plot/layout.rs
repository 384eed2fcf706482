//! The figure's layout: the title fitted to the width (smaller, then wrapped), panels stacked
//! with the same plot width, tick labels sized before drawing, and the legend column at the
//! right of the plot areas, so that it never covers a curve.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{plottable, Axis, MIN_TICKS};
use super::draw::{draw_panel, PanelPlan, Place, SeriesData, Texts};
use super::geometry::{FigureGeometry, Rect};
use super::style::Metrics;
use super::{plot_err, segments, Panel, PlotOptions};
use crate::{OutputError, Table};

/// The smallest text drawn, in pixels: a title or legend shrinks to this, then wraps or is
/// shortened.
const MIN_FONT: f64 = 8.0;

/// Render the figure into `root` and say where everything went.
pub(crate) fn render<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    table: &Table,
    panels: &[Panel],
    opts: &PlotOptions,
) -> Result<FigureGeometry, OutputError> {
    let m = Metrics::for_size(opts.width, opts.height);
    root.fill(&WHITE).map_err(plot_err)?;
    let mut texts = Texts {
        root: &root,
        boxes: Vec::new(),
    };
    let (w, h) = (opts.width as i32, opts.height as i32);
    let margin = m.em(0.6) as i32;
    let mut top = margin;
    if !opts.title.is_empty() {
        let (size, lines) = fit_text(&texts, &opts.title, m.title, w - 2 * margin, 3)?;
        for line in &lines {
            let (lw, lh) = texts.size(line, size)?;
            texts.draw(line, size, ((w - lw) / 2, top), false)?;
            top += lh.max((size * 1.2) as i32);
        }
        top += m.em(0.2) as i32;
    }
    let n = panels.len() as i32;
    let em = |f: f64| m.em(f) as i32;
    // Room above each panel for its axis note (×10⁻³), below for ticks (and x labels).
    let gap = em(1.5);
    let x_area_bottom = em(3.1);
    let x_area_inner = em(0.6);
    let fixed = top + margin + x_area_bottom + (n - 1) * x_area_inner + n * gap;
    let plot_h = (h - fixed) / n;
    if plot_h < em(3.0) {
        return Err(OutputError::Plot(format!(
            "a {}x{} figure is too small for {n} panels",
            opts.width, opts.height
        )));
    }
    let y_ticks = (f64::from(plot_h) / (1.8 * m.font)).clamp(MIN_TICKS as f64, 10.0) as usize;
    let mut plans = plans(table, panels, opts, y_ticks);

    // The legend column: the widest entry of any panel, in a font that fits.
    let names: Vec<Vec<String>> = plans
        .iter()
        .map(|p| {
            p.series
                .iter()
                .map(|s| s.name.clone())
                .chain(opts.mark.iter().map(|m| m.label.clone()))
                .collect()
        })
        .collect();
    let most = names.iter().map(Vec::len).max().unwrap_or(0);
    let mut legend_font = (m.font * 0.9)
        .min(f64::from(plot_h) / (1.35 * most.max(1) as f64 + 0.8))
        .max(MIN_FONT);
    let max_legend = (w as f64 * 0.3) as i32;
    let entry_w = |texts: &Texts<DB>, s: &str, size: f64| -> Result<i32, OutputError> {
        Ok(texts.size(s, size)?.0 + (size * 3.6).round() as i32)
    };
    let widest = |texts: &Texts<DB>, size: f64| -> Result<i32, OutputError> {
        let mut widest = 0;
        for s in names
            .iter()
            .flatten()
            .chain(opts.mark.iter().map(|m| &m.label))
        {
            widest = widest.max(entry_w(texts, s, size)?);
        }
        Ok(widest)
    };
    while widest(&texts, legend_font)? > max_legend && legend_font > MIN_FONT {
        legend_font = (legend_font * 0.9).max(MIN_FONT);
    }
    let mut legend_names = Vec::new();
    for panel_names in &names {
        let mut fitted = Vec::new();
        for s in panel_names {
            fitted.push(shorten(
                &texts,
                s,
                legend_font,
                max_legend - (legend_font * 3.6) as i32,
            )?);
        }
        legend_names.push(fitted);
    }
    let mut legend_w = 0;
    for s in legend_names.iter().flatten() {
        legend_w = legend_w.max(entry_w(&texts, s, legend_font)?);
    }
    let legend_w = legend_w.min(max_legend) + (legend_font * 0.4) as i32;

    let mut label_w = 0;
    for plan in &plans {
        for label in plan.y.labels() {
            label_w = label_w.max(texts.size(&label, m.font)?.0);
        }
    }
    // y labels: smaller, then on two lines, then shortened, to fit the panel's height.
    let mut y_label_lines = 0;
    for plan in &mut plans {
        if plan.y_label.is_empty() {
            continue;
        }
        let (size, lines) = fit_text(&texts, &plan.y_label, m.font, plot_h, 2)?;
        y_label_lines = y_label_lines.max(lines.len());
        plan.y_label_font = size;
        plan.y_label_lines = lines;
    }
    let line_h = texts.size("Xg", m.font)?.1;
    let y_label_col = if y_label_lines > 0 {
        y_label_lines as i32 * line_h + em(0.4)
    } else {
        0
    };
    let x0 = margin + y_label_col + label_w + em(0.35) + em(0.3);
    let legend_x = w - margin - legend_w;
    let x1 = legend_x - em(0.8);
    let plot_w = x1 - x0;
    if plot_w < em(3.0) {
        return Err(OutputError::Plot(format!(
            "a {}x{} figure is too narrow for its labels and legend",
            opts.width, opts.height
        )));
    }
    let x_label = shorten(&texts, &opts.x_label, m.font, plot_w)?;
    let x = x_axis(&texts, table, opts, plot_w, m)?;

    let mut geometry = Vec::new();
    let mut y = top;
    for (k, plan) in plans.iter().enumerate() {
        let plot = Rect::at(x0, y + gap, plot_w, plot_h);
        let place = Place {
            metrics: m,
            plot,
            y_label_x: margin,
            legend_x,
            legend_font,
            legend_names: legend_names[k].clone(),
        };
        geometry.push(draw_panel(
            &mut texts,
            &x,
            plan,
            &x_label,
            opts.mark.as_ref(),
            &place,
        )?);
        y = plot.y1 + x_area_inner;
    }
    root.present().map_err(plot_err)?;
    Ok(FigureGeometry {
        width: opts.width,
        height: opts.height,
        texts: texts.boxes,
        panels: geometry,
        x_ticks: x.labels(),
    })
}

/// Each panel's y axis and curves.
fn plans(table: &Table, panels: &[Panel], opts: &PlotOptions, y_ticks: usize) -> Vec<PanelPlan> {
    panels
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let values = p.columns.iter().flat_map(|&c| {
                table.rows.iter().filter_map(move |r| {
                    let x = r.first().copied().unwrap_or(f64::NAN);
                    // The y range only counts points that will be drawn.
                    plottable(x, opts.log_x).then(|| r.get(c).copied().unwrap_or(f64::NAN))
                })
            });
            PanelPlan {
                y: Axis::new(values, p.log_y, true, y_ticks),
                y_label: p.y_label.clone(),
                y_label_lines: Vec::new(),
                y_label_font: 0.0,
                bottom: i + 1 == panels.len(),
                series: p
                    .columns
                    .iter()
                    .map(|&c| SeriesData {
                        name: table.columns[c].clone(),
                        segments: segments(table, c, opts.log_x, p.log_y),
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The shared x axis, with as many ticks as fit without their labels touching.
fn x_axis<DB: DrawingBackend>(
    texts: &Texts<DB>,
    table: &Table,
    opts: &PlotOptions,
    plot_w: i32,
    m: Metrics,
) -> Result<Axis, OutputError> {
    // The mark is inside the x range even when the rows end before it.
    let x_values: Vec<f64> = table
        .rows
        .iter()
        .map(|r| r.first().copied().unwrap_or(f64::NAN))
        .chain(opts.mark.as_ref().map(|m| m.x))
        .collect();
    let mut max = (f64::from(plot_w) / (3.5 * m.font)).clamp(MIN_TICKS as f64, 12.0) as usize;
    loop {
        let x = Axis::new(x_values.iter().copied(), opts.log_x, false, max);
        let mut widest = 0;
        for l in x.labels() {
            widest = widest.max(texts.size(&l, m.font)?.0);
        }
        let room = x.ticks.len() as i32 * (widest + m.em(1.0) as i32);
        if room <= plot_w || max <= MIN_TICKS {
            return Ok(x);
        }
        max -= 1;
    }
}

/// The font size and lines of `title`: up to a quarter smaller until it fits `width`, then
/// wrapped at spaces into at most `max_lines` lines, the last shortened if need be.
fn fit_text<DB: DrawingBackend>(
    texts: &Texts<DB>,
    title: &str,
    size: f64,
    width: i32,
    max_lines: usize,
) -> Result<(f64, Vec<String>), OutputError> {
    let mut size = size;
    let floor = (size * 0.75).max(MIN_FONT);
    while texts.size(title, size)?.0 > width && size > floor {
        size = (size * 0.92).max(floor);
    }
    let mut lines: Vec<String> = Vec::new();
    for word in title.split_whitespace() {
        let joined = match lines.last() {
            Some(last) => format!("{last} {word}"),
            None => word.to_string(),
        };
        if lines.is_empty() || lines.len() >= max_lines || texts.size(&joined, size)?.0 <= width {
            match lines.last_mut() {
                Some(last) => *last = joined,
                None => lines.push(joined),
            }
        } else {
            lines.push(word.to_string());
        }
    }
    let mut fitted = Vec::new();
    for line in &lines {
        fitted.push(shorten(texts, line, size, width)?);
    }
    Ok((size, fitted))
}

/// `text` cut short with an ellipsis to fit `width` pixels at `size`.
fn shorten<DB: DrawingBackend>(
    texts: &Texts<DB>,
    text: &str,
    size: f64,
    width: i32,
) -> Result<String, OutputError> {
    if texts.size(text, size)?.0 <= width {
        return Ok(text.to_string());
    }
    let chars: Vec<char> = text.chars().collect();
    for keep in (0..chars.len()).rev() {
        let s: String = chars[..keep].iter().collect::<String>() + "…";
        if texts.size(&s, size)?.0 <= width {
            return Ok(s);
        }
    }
    Ok(String::new())
}
