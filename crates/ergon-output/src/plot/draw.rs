//! Drawing one panel: grid, axes, curves, legend and frame, for any backend and any mix of
//! linear and log axes.

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::axis::Axis;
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
    /// The bottom panel carries the x tick numbers and the x label.
    pub bottom: bool,
    pub series: Vec<SeriesData>,
}

/// Pixel sizes shared by all panels of a figure.
pub(crate) struct Layout {
    pub metrics: Metrics,
    pub y_area: u32,
    pub x_area_bottom: u32,
    pub x_area_inner: u32,
    pub gap: u32,
    pub right: u32,
    pub left: u32,
}

/// Draw `plan` into `area` with the shared x axis `x`.
pub(crate) fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: &Axis,
    plan: &PanelPlan,
    x_label: &str,
    mark: Option<&Mark>,
    layout: &Layout,
) -> Result<(), OutputError> {
    // plotters types a chart by its coordinates, so each mix of scales is its own instance.
    let (xr, yr) = (x.lo..x.hi, plan.y.lo..plan.y.hi);
    match (x.log, plan.y.log) {
        (false, false) => draw_with(area, xr, yr, x, plan, x_label, mark, layout),
        (true, false) => draw_with(area, xr.log_scale(), yr, x, plan, x_label, mark, layout),
        (false, true) => draw_with(area, xr, yr.log_scale(), x, plan, x_label, mark, layout),
        (true, true) => draw_with(
            area,
            xr.log_scale(),
            yr.log_scale(),
            x,
            plan,
            x_label,
            mark,
            layout,
        ),
    }
}

#[allow(clippy::too_many_arguments)]
fn draw_with<DB, XS, YS>(
    area: &DrawingArea<DB, Shift>,
    xs: XS,
    ys: YS,
    x: &Axis,
    plan: &PanelPlan,
    x_label: &str,
    mark: Option<&Mark>,
    layout: &Layout,
) -> Result<(), OutputError>
where
    DB: DrawingBackend,
    XS: AsRangedCoord<Value = f64>,
    YS: AsRangedCoord<Value = f64>,
    XS::CoordDescType: ValueFormatter<f64>,
    YS::CoordDescType: ValueFormatter<f64>,
{
    let m = &layout.metrics;
    let x_area = if plan.bottom {
        layout.x_area_bottom
    } else {
        layout.x_area_inner
    };
    let mut chart = ChartBuilder::on(area)
        .margin_top(layout.gap)
        .margin_right(layout.right)
        .margin_left(layout.left)
        .x_label_area_size(x_area)
        .y_label_area_size(layout.y_area)
        .build_cartesian_2d(xs, ys)
        .map_err(plot_err)?;

    let font = (style::FAMILY, m.font).into_font().color(&BLACK);
    let x_fmt = |v: &f64| {
        if plan.bottom {
            x.label(*v)
        } else {
            String::new()
        }
    };
    let y_fmt = |v: &f64| plan.y.label(*v);
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(x.max_ticks)
        .y_labels(plan.y.max_ticks)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .axis_style(BLACK.stroke_width(1))
        .bold_line_style(GRID_BOLD.stroke_width(1))
        .light_line_style(GRID_LIGHT.stroke_width(1))
        // plotters spends the light-line budget per labelled tick; a log axis needs enough
        // for the 2..9 of every decade.
        .x_max_light_lines(if x.log { 10 } else { 4 })
        .y_max_light_lines(if plan.y.log { 10 } else { 4 })
        .set_all_tick_mark_size(m.em(0.35))
        .label_style(font.clone())
        .axis_desc_style(font.clone());
    if !plan.y_label.is_empty() {
        mesh.y_desc(plan.y_label.as_str());
    }
    if plan.bottom && !x_label.is_empty() {
        mesh.x_desc(x_label);
    }
    mesh.draw().map_err(plot_err)?;

    let width = m.line;
    for (i, series) in plan.series.iter().enumerate() {
        let (colour, dash) = series_style(i);
        let line = colour.stroke_width(width);
        let legend_len = m.em(2.2) as i32;
        let empty = [Vec::new()];
        let segments: &[Vec<(f64, f64)>] = if series.segments.is_empty() {
            // Still draw an empty path so that the legend lists the column.
            &empty
        } else {
            &series.segments
        };
        for (k, seg) in segments.iter().enumerate() {
            let anno = match dash {
                None => chart
                    .draw_series(LineSeries::new(seg.iter().copied(), line))
                    .map_err(plot_err)?,
                Some((on, off)) => chart
                    .draw_series(DashedLineSeries::new(
                        seg.iter().copied(),
                        on * width,
                        off * width,
                        line,
                    ))
                    .map_err(plot_err)?,
            };
            if k > 0 {
                continue;
            }
            anno.label(series.name.as_str());
            match dash {
                None => {
                    anno.legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + legend_len, y)], line)
                    });
                }
                Some((on, off)) => {
                    anno.legend(move |(x, y)| {
                        DashedPathElement::new(
                            vec![(x, y), (x + legend_len, y)],
                            on * width,
                            off * width,
                            line,
                        )
                    });
                }
            }
        }
    }

    if let Some(mark) = mark {
        // Black and dashed: no curve is drawn so (the series cycle through colours).
        let (lo, hi) = (plan.y.lo, plan.y.hi);
        let pen = BLACK.stroke_width(width.max(2));
        let (on, off) = (4 * width.max(2), 3 * width.max(2));
        let legend_len = m.em(2.2) as i32;
        chart
            .draw_series(DashedLineSeries::new(
                [(mark.x, lo), (mark.x, hi)],
                on,
                off,
                pen,
            ))
            .map_err(plot_err)?
            .label(mark.label.as_str())
            .legend(move |(x, y)| {
                DashedPathElement::new(vec![(x, y), (x + legend_len, y)], on, off, pen)
            });
    }

    // Close the frame, as report figures are: plotters draws only the left and bottom axes.
    let frame = chart.plotting_area().strip_coord_spec();
    let (w, h) = frame.dim_in_pixel();
    let (r, b) = (w as i32 - 1, h as i32 - 1);
    frame
        .draw(&PathElement::new(
            vec![(0, 0), (r, 0), (r, b)],
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;

    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .margin(m.em(0.6))
        .legend_area_size(m.em(2.8))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.stroke_width(1))
        .label_font(font)
        .draw()
        .map_err(plot_err)?;
    Ok(())
}
