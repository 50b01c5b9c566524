//! The declarative plot layer: a [`Figure`] is panels of lines, marks, dots and coloured lines,
//! drawn by [`draw_figure`] on any plotters backend and written as PNG and SVG by [`render`].

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Line style.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// Continuous.
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dashes (dots at line width).
    Dotted,
}

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// Data points.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Style.
    pub stroke: Stroke,
    /// Width (px).
    pub width: u32,
}

/// A vertical (x = const) or horizontal (y = const) reference line with a label.
#[derive(Clone, Debug)]
pub struct Mark {
    /// Position along the axis.
    pub at: f64,
    /// Label (drawn beside the line).
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Where along the line the label sits, as a fraction of the plot (0 = bottom / left).
    pub height: f64,
    /// Which side of a vertical line the label goes.
    pub side: Side,
}

/// Side of a vertical mark's label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Right when it fits, else left.
    Auto,
    /// Left of the line.
    Left,
}

/// A highlighted data point.
#[derive(Clone, Debug)]
pub struct Dot {
    /// Position.
    pub at: (f64, f64),
    /// Label drawn beside it.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Label offset (px) from the point; a negative x right-aligns the label that far left of it.
    pub offset: (i32, i32),
}

/// A line coloured segment by segment (the Campbell diagram).
#[derive(Clone, Debug)]
pub struct ColouredLine {
    /// Points with the colour value of each.
    pub points: Vec<(f64, f64, f64)>,
}

/// A filled rectangle in the colour of its value (a heat map's cell).
#[derive(Clone, Debug)]
pub struct Cell {
    /// x extent.
    pub x: Range<f64>,
    /// y extent.
    pub y: Range<f64>,
    /// The colour value.
    pub value: f64,
}

/// Colour scale of [`ColouredLine`]s and [`Cell`]s: a two-slope diverging map (blue below 0,
/// red above), or, when `sequential`, viridis from `min` to `max`.
#[derive(Clone, Debug)]
pub struct ColourScale {
    /// Lowest value (< 0) mapped to full blue.
    pub min: f64,
    /// Highest value (> 0) mapped to full red.
    pub max: f64,
    /// Title of the colour bar.
    pub title: String,
    /// Tick values.
    pub ticks: Vec<f64>,
    /// Viridis over [min, max] instead of the diverging map.
    pub sequential: bool,
}

/// Viridis at 0, ¼, ½, ¾, 1 (matplotlib's table), interpolated linearly between.
const VIRIDIS: [(f64, f64, f64); 5] = [
    (68.0, 1.0, 84.0),
    (59.0, 82.0, 139.0),
    (33.0, 145.0, 140.0),
    (94.0, 201.0, 98.0),
    (253.0, 231.0, 37.0),
];

impl ColourScale {
    /// u in [−1, 1]: value/|min| below 0, value/max above (sequential: linear in [min, max]).
    fn normalise(&self, value: f64) -> f64 {
        if self.sequential {
            let span = (self.max - self.min).max(f64::MIN_POSITIVE);
            return (2.0 * (value - self.min) / span - 1.0).clamp(-1.0, 1.0);
        }
        if value < 0.0 {
            (value / -self.min).max(-1.0)
        } else {
            (value / self.max).min(1.0)
        }
    }

    /// The colour of a value.
    pub fn colour(&self, value: f64) -> RGBColor {
        let u = self.normalise(value);
        if self.sequential {
            let x = 2.0 * (u + 1.0);
            let k = (x.floor() as usize).min(3);
            let (a, b, t) = (VIRIDIS[k], VIRIDIS[k + 1], x - k as f64);
            let mix = |a: f64, b: f64| (a + t * (b - a)).round() as u8;
            return RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2));
        }
        let mid = (150.0, 150.0, 150.0);
        let end = if u < 0.0 {
            (20.0, 70.0, 210.0)
        } else {
            (215.0, 25.0, 25.0)
        };
        let t = u.abs();
        let mix = |a: f64, b: f64| (a + t * (b - a)).round() as u8;
        RGBColor(mix(mid.0, end.0), mix(mid.1, end.1), mix(mid.2, end.2))
    }
}

/// A linear secondary axis: value = primary·scale + offset.
#[derive(Clone, Debug)]
pub struct Secondary {
    /// Axis description.
    pub desc: String,
    /// Scale.
    pub scale: f64,
    /// Offset.
    pub offset: f64,
}

/// One chart.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// x-axis description (with unit).
    pub x_desc: String,
    /// y-axis description (with unit).
    pub y_desc: String,
    /// x range.
    pub x: Range<f64>,
    /// y range.
    pub y: Range<f64>,
    /// Lines.
    pub lines: Vec<Line>,
    /// Vertical marks.
    pub vmarks: Vec<Mark>,
    /// Horizontal marks.
    pub hmarks: Vec<Mark>,
    /// Highlighted points.
    pub dots: Vec<Dot>,
    /// Coloured lines and their scale.
    pub coloured: Option<(Vec<ColouredLine>, ColourScale)>,
    /// Heat-map cells, in the colours of `coloured`'s scale.
    pub cells: Vec<Cell>,
    /// Legend position.
    pub legend: SeriesLabelPosition,
    /// Scientific tick labels on y.
    pub y_scientific: bool,
    /// Secondary x axis (top).
    pub top_axis: Option<Secondary>,
    /// Secondary y axis (right).
    pub right_axis: Option<Secondary>,
}

impl Panel {
    pub(crate) fn new(
        title: &str,
        x_desc: &str,
        y_desc: &str,
        x: Range<f64>,
        y: Range<f64>,
    ) -> Self {
        Self {
            title: title.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            x,
            y,
            lines: Vec::new(),
            vmarks: Vec::new(),
            hmarks: Vec::new(),
            dots: Vec::new(),
            coloured: None,
            cells: Vec::new(),
            legend: SeriesLabelPosition::UpperRight,
            y_scientific: false,
            top_axis: None,
            right_axis: None,
        }
    }
}

/// One figure: a title, panels side by side and notes below.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem.
    pub name: String,
    /// Figure title.
    pub title: String,
    /// Panels, left to right.
    pub panels: Vec<Panel>,
    /// Lines of text under the panels.
    pub notes: Vec<String>,
    /// Size (px).
    pub size: (u32, u32),
}

// Okabe–Ito colour-blind-safe palette.
pub(crate) const BLUE: RGBColor = RGBColor(0, 114, 178);
pub(crate) const ORANGE: RGBColor = RGBColor(230, 159, 0);
pub(crate) const GREEN: RGBColor = RGBColor(0, 158, 115);
pub(crate) const VERMILION: RGBColor = RGBColor(213, 94, 0);
pub(crate) const PURPLE: RGBColor = RGBColor(204, 121, 167);
pub(crate) const GREY: RGBColor = RGBColor(120, 120, 120);
pub(crate) const DARK: RGBColor = RGBColor(30, 30, 30);

const FONT: &str = "sans-serif";
const TITLE_PX: u32 = 30;
const CAPTION_PX: u32 = 24;
const DESC_PX: u32 = 22;
const TICK_PX: u32 = 19;
const LEGEND_PX: u32 = 18;
const NOTE_PX: u32 = 18;

// ---------------------------------------------------------------------------------------------
// Ranges and ticks.

/// About `count` round tick values in [lo, hi].
pub(crate) fn nice_ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let span = hi - lo;
    let raw = span / count as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Largest value (−∞ for none).
pub(crate) fn max_of(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(f64::NEG_INFINITY, f64::max)
}

/// Smallest value (+∞ for none).
pub(crate) fn min_of(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(f64::INFINITY, f64::min)
}

/// A y range with 8 % headroom above (and below, for negative data).
pub(crate) fn padded(lo: f64, hi: f64) -> Range<f64> {
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let lo = if lo < 0.0 { lo - 0.08 * span } else { 0.0 };
    lo..hi + 0.12 * span
}

/// Every `step`-th element plus the last (thinner lines for the SVG; the data keep full rate).
pub(crate) fn thin<T: Clone>(v: &[T], step: usize) -> Vec<T> {
    let mut out: Vec<T> = v.iter().step_by(step.max(1)).cloned().collect();
    if let Some(last) = v.last()
        && !(v.len() - 1).is_multiple_of(step.max(1))
    {
        out.push(last.clone());
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Drawing (any plotters backend).

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Register the bundled DejaVu Sans as "sans-serif" (once).
pub(crate) fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("assets/fonts/DejaVuSans.ttf: not a usable font"))
    }
}

fn plot_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

fn sci(v: &f64) -> String {
    if *v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    format!("{m:.1}e{e}")
}

fn plain(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}").trim_end_matches(".0").to_string()
    } else {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Draw a figure onto a drawing area.
pub fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> Result<()> {
    root.fill(&WHITE).map_err(plot_error)?;
    let (_, height) = root.dim_in_pixel();
    let notes_px = (fig.notes.len() as u32) * (NOTE_PX + 8) + 16;
    let (top, notes) = root.split_vertically(height - notes_px);
    let body = top
        .titled(&fig.title, (FONT, TITLE_PX).into_font().color(&DARK))
        .map_err(plot_error)?;
    for (k, line) in fig.notes.iter().enumerate() {
        notes
            .draw(&Text::new(
                line.as_str(),
                (24, 4 + k as i32 * (NOTE_PX as i32 + 8)),
                (FONT, NOTE_PX).into_font().color(&DARK),
            ))
            .map_err(plot_error)?;
    }
    let areas = body.split_evenly((1, fig.panels.len()));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> Result<()> {
    let (chart_area, bar_area) = if panel.coloured.is_some() {
        let (w, _) = area.dim_in_pixel();
        let (a, b) = area.split_horizontally(w - 190);
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    let mut builder = ChartBuilder::on(&chart_area);
    builder
        .margin(14)
        .margin_right(30)
        .x_label_area_size(64)
        .y_label_area_size(if panel.y_scientific { 120 } else { 96 });
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FONT, CAPTION_PX).into_font().color(&DARK));
    }
    if panel.top_axis.is_some() {
        builder.top_x_label_area_size(64);
    }
    if panel.right_axis.is_some() {
        builder.right_y_label_area_size(110);
    }
    let chart = builder
        .build_cartesian_2d(panel.x.clone(), panel.y.clone())
        .map_err(plot_error)?;
    if panel.top_axis.is_some() || panel.right_axis.is_some() {
        // The secondary coordinates take over the top and right label areas; set them before the
        // primary mesh is drawn, or the primary labels are drawn there too.
        let map = |s: &Option<Secondary>, r: &Range<f64>| match s {
            Some(s) => (r.start * s.scale + s.offset)..(r.end * s.scale + s.offset),
            None => r.clone(),
        };
        let mut dual = chart.set_secondary_coord(
            map(&panel.top_axis, &panel.x),
            map(&panel.right_axis, &panel.y),
        );
        draw_primary(&mut dual, panel)?;
        let mut axes = dual.configure_secondary_axes();
        axes.label_style((FONT, TICK_PX).into_font().color(&DARK))
            .axis_desc_style((FONT, DESC_PX).into_font().color(&DARK))
            .x_label_formatter(&plain)
            .y_label_formatter(&plain);
        if let Some(s) = &panel.top_axis {
            axes.x_desc(s.desc.as_str());
        }
        if let Some(s) = &panel.right_axis {
            axes.y_desc(s.desc.as_str());
        }
        axes.draw().map_err(plot_error)?;
    } else {
        let mut chart = chart;
        draw_primary(&mut chart, panel)?;
    }
    if let (Some(bar), Some((_, scale))) = (bar_area, &panel.coloured) {
        draw_colour_bar(&bar, scale)?;
    }
    Ok(())
}

/// Width of a text in pixels (the layout estimate of the font).
fn text_width(font: &FontDesc<'_>, text: &str) -> i32 {
    font.box_size(text)
        .map_or(text.chars().count() as i32 * 10, |(w, _)| w as i32)
}

/// The data of a panel on its primary coordinates: mesh, reference lines, coloured lines, lines,
/// dots and the legend, in that order (later items draw over earlier ones).
fn draw_primary<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
) -> Result<()> {
    draw_mesh(chart, panel)?;
    // Reference lines first, so the data draw over them.
    draw_hmarks(chart, panel)?;
    draw_vmarks(chart, panel)?;
    draw_coloured(chart, panel)?;
    draw_lines(chart, panel)?;
    draw_dots(chart, panel)?;
    draw_legend(chart, panel)
}

/// The font of mark, dot and legend labels.
fn label_font() -> FontDesc<'static> {
    (FONT, LEGEND_PX).into_font()
}

fn draw_mesh<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>, panel: &Panel) -> Result<()> {
    let y_fmt: &dyn Fn(&f64) -> String = if panel.y_scientific { &sci } else { &plain };
    chart
        .configure_mesh()
        .x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .axis_desc_style((FONT, DESC_PX).into_font().color(&DARK))
        .label_style((FONT, TICK_PX).into_font().color(&DARK))
        .x_label_formatter(&plain)
        .y_label_formatter(y_fmt)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .x_labels(10)
        .y_labels(9)
        .draw()
        .map_err(plot_error)?;
    Ok(())
}

/// Horizontal marks: a dashed line across the plot, the label at `height` along it.
fn draw_hmarks<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
) -> Result<()> {
    let (x0, x1) = (panel.x.start, panel.x.end);
    let label_font = label_font();
    for m in &panel.hmarks {
        let style = ShapeStyle::from(&m.color).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, m.at), (x1, m.at)],
                10,
                6,
                style,
            ))
            .map_err(plot_error)?;
        if !m.label.is_empty() {
            let x = x0 + m.height * (x1 - x0);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((x, m.at))
                        + Text::new(
                            m.label.clone(),
                            (4, -26),
                            label_font.clone().color(&m.color),
                        ),
                ))
                .map_err(plot_error)?;
        }
    }
    Ok(())
}

/// Vertical marks inside the x range: a dashed line, the label at `height` beside it.
fn draw_vmarks<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
) -> Result<()> {
    let (x0, x1) = (panel.x.start, panel.x.end);
    let (y0, y1) = (panel.y.start, panel.y.end);
    let plot_w = chart.plotting_area().dim_in_pixel().0 as f64;
    let px_per_x = plot_w / (x1 - x0);
    let label_font = label_font();
    for m in panel.vmarks.iter().filter(|m| m.at >= x0 && m.at <= x1) {
        let style = ShapeStyle::from(&m.color).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(m.at, y0), (m.at, y1)],
                10,
                6,
                style,
            ))
            .map_err(plot_error)?;
        let y = y0 + m.height * (y1 - y0);
        // Right of the line when the label fits there, else left of it.
        let width = text_width(&label_font, &m.label);
        let room = ((x1 - m.at) * px_per_x) as i32;
        let dx = if m.side == Side::Auto && width + 12 < room {
            6
        } else {
            -6 - width
        };
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((m.at, y))
                    + Text::new(
                        m.label.clone(),
                        (dx, -10),
                        label_font.clone().color(&m.color),
                    ),
            ))
            .map_err(plot_error)?;
    }
    Ok(())
}

/// Coloured lines: each segment in the colour of the mean of its two end values.
fn draw_coloured<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
) -> Result<()> {
    if let Some((lines, scale)) = &panel.coloured {
        chart
            .draw_series(panel.cells.iter().map(|c| {
                Rectangle::new(
                    [(c.x.start, c.y.start), (c.x.end, c.y.end)],
                    scale.colour(c.value).filled(),
                )
            }))
            .map_err(plot_error)?;
        for line in lines {
            for w in line.points.windows(2) {
                let color = scale.colour(0.5 * (w[0].2 + w[1].2));
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(w[0].0, w[0].1), (w[1].0, w[1].1)],
                        color.stroke_width(5),
                    )))
                    .map_err(plot_error)?;
            }
        }
    }
    Ok(())
}

/// The lines, each registered with its legend entry.
fn draw_lines<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>, panel: &Panel) -> Result<()> {
    for line in &panel.lines {
        let style = ShapeStyle::from(&line.color).stroke_width(line.width);
        let pts = line.points.clone();
        let anno = match line.stroke {
            Stroke::Solid => chart.draw_series(LineSeries::new(pts, style)),
            Stroke::Dashed => chart.draw_series(DashedLineSeries::new(pts, 14, 8, style)),
            Stroke::Dotted => chart.draw_series(DashedLineSeries::new(pts, 3, 6, style)),
        }
        .map_err(plot_error)?;
        let stroke = line.stroke;
        anno.label(line.label.clone()).legend(move |(x, y)| {
            let (size, gap) = match stroke {
                Stroke::Solid => (60, 1),
                Stroke::Dashed => (14, 8),
                Stroke::Dotted => (3, 6),
            };
            DashedPathElement::new(vec![(x, y), (x + 44, y)], size, gap, style)
        });
    }
    Ok(())
}

/// The highlighted points and their labels.
fn draw_dots<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>, panel: &Panel) -> Result<()> {
    let label_font = label_font();
    for d in &panel.dots {
        chart
            .draw_series(std::iter::once(Circle::new(
                d.at,
                7,
                ShapeStyle::from(&d.color).filled(),
            )))
            .map_err(plot_error)?;
        if !d.label.is_empty() {
            let (dx, dy) = d.offset;
            let dx = if dx < 0 {
                dx - text_width(&label_font, &d.label)
            } else {
                dx
            };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(d.at)
                        + Text::new(
                            d.label.clone(),
                            (dx, dy),
                            label_font.clone().color(&d.color),
                        ),
                ))
                .map_err(plot_error)?;
        }
    }
    Ok(())
}

/// The legend of the lines (none without lines).
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
) -> Result<()> {
    if !panel.lines.is_empty() {
        chart
            .configure_series_labels()
            .position(panel.legend.clone())
            .margin(12)
            .legend_area_size(52)
            .label_font((FONT, LEGEND_PX).into_font().color(&DARK))
            .background_style(WHITE.mix(0.92))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(plot_error)?;
    }
    Ok(())
}

fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: &ColourScale,
) -> Result<()> {
    let h = area.dim_in_pixel().1 as i32;
    let (top, bottom) = (90, h - 100);
    let (left, right) = (24, 54);
    let font = (FONT, TICK_PX).into_font().color(&DARK);
    for (k, line) in scale.title.split('\n').enumerate() {
        area.draw(&Text::new(
            line.to_string(),
            (8, 20 + 24 * k as i32),
            (FONT, LEGEND_PX).into_font().color(&DARK),
        ))
        .map_err(plot_error)?;
    }
    let y_of = |u: f64| bottom - ((u + 1.0) / 2.0 * (bottom - top) as f64).round() as i32;
    let steps = 200;
    for k in 0..steps {
        let u0 = -1.0 + 2.0 * k as f64 / steps as f64;
        let u1 = -1.0 + 2.0 * (k + 1) as f64 / steps as f64;
        let mid = 0.5 * (u0 + u1);
        let value = if scale.sequential {
            scale.min + 0.5 * (mid + 1.0) * (scale.max - scale.min)
        } else if mid < 0.0 {
            -mid * scale.min
        } else {
            mid * scale.max
        };
        area.draw(&Rectangle::new(
            [(left, y_of(u1)), (right, y_of(u0))],
            scale.colour(value).filled(),
        ))
        .map_err(plot_error)?;
    }
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        DARK.stroke_width(1),
    ))
    .map_err(plot_error)?;
    for &t in &scale.ticks {
        let y = y_of(scale.normalise(t));
        area.draw(&PathElement::new(
            vec![(right, y), (right + 8, y)],
            DARK.stroke_width(2),
        ))
        .map_err(plot_error)?;
        area.draw(&Text::new(
            plain(&t),
            (right + 14, y - (TICK_PX as i32) / 2),
            font.clone(),
        ))
        .map_err(plot_error)?;
    }
    Ok(())
}

/// Write `DIR/NAME.png` and `DIR/NAME.svg`, each renamed into place only when complete
/// ([`recorder::OutputFile`]).
pub fn render(fig: &Figure, dir: &Path) -> Result<[PathBuf; 2]> {
    register_font()?;
    let png = dir.join(format!("{}.png", fig.name));
    let svg = dir.join(format!("{}.svg", fig.name));
    let (w, h) = fig.size;
    let mut rgb = vec![0_u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, fig.size).into_drawing_area();
        draw_figure(&root, fig).with_context(|| format!("{}", png.display()))?;
        root.present().map_err(plot_error)?;
    }
    write_png(&png, &rgb, fig.size)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, fig.size).into_drawing_area();
        draw_figure(&root, fig).with_context(|| format!("{}", svg.display()))?;
        root.present().map_err(plot_error)?;
    }
    crate::commands::output::write_atomically(&svg, text.as_bytes())?;
    Ok([png, svg])
}

/// The RGB pixels as a PNG file, encoded as plotters' own bitmap encoder does (image's
/// `PngEncoder` with its defaults, through a `BufWriter`).
fn write_png(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<()> {
    use image::ImageEncoder as _;
    let file = recorder::OutputFile::create(path)?;
    let partial = file.partial_path().to_owned();
    let mut out = std::io::BufWriter::new(file);
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| match e {
            image::ImageError::IoError(source) => anyhow::Error::new(recorder::OutputError {
                path: partial.clone(),
                step: "write",
                source,
            }),
            other => anyhow!("{}: cannot encode: {other}", partial.display()),
        })?;
    let file = out.into_inner().map_err(|e| recorder::OutputError {
        path: partial,
        step: "write",
        source: e.into_error(),
    })?;
    file.commit()?;
    Ok(())
}
