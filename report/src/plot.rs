//! SVG figures drawn with plotters (SVG backend only, text kept as SVG `<text>`): line charts with
//! a linear or logarithmic x axis, stacked panels (Bode diagrams, step + load zooms) and
//! categorical region maps (feasible regions over the (ωc, φm) rectangle).
//!
//! Every figure is described by plain data ([`LineChart`], [`RegionMap`]) and rendered by
//! [`Figure::to_svg`], so the study code never touches plotters.

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{ReportError, Result};

/// Line colours, in the order series are usually added (measured, then reference, ...).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(0, 0, 0),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

/// How a series is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    Solid,
    /// Dashed, drawn on top: used for the exact reference so both curves stay visible.
    Dashed,
    /// Circles at the data points, no line.
    Markers,
}

/// One curve of a line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub stroke: Stroke,
    /// Index into [`PALETTE`] (wraps around).
    pub color: usize,
}

impl Series {
    pub fn new(
        label: impl Into<String>,
        x: Vec<f64>,
        y: Vec<f64>,
        stroke: Stroke,
        color: usize,
    ) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            stroke,
            color,
        }
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPosition {
    UpperRight,
    LowerRight,
    UpperLeft,
    LowerLeft,
}

/// A marked point with a text label (e.g. "ωc = 40 rad/s").
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    pub x: f64,
    pub y: f64,
    pub text: String,
}

/// A 2-D line chart. Ranges default to the data's extent (with 5 % padding on y).
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    /// Logarithmic y axis (for quantities spanning decades); non-positive values are skipped.
    pub log_y: bool,
    pub series: Vec<Series>,
    pub annotations: Vec<Annotation>,
    /// Vertical guide lines at these x values (dotted grey).
    pub vlines: Vec<f64>,
    /// Horizontal guide lines at these y values (dotted grey).
    pub hlines: Vec<f64>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub legend: LegendPosition,
}

impl LineChart {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            series: Vec::new(),
            annotations: Vec::new(),
            vlines: Vec::new(),
            hlines: Vec::new(),
            x_range: None,
            y_range: None,
            legend: LegendPosition::LowerRight,
        }
    }

    /// The x and y ranges actually drawn: given ranges, or the finite data's extent.
    pub fn ranges(&self) -> Result<((f64, f64), (f64, f64))> {
        let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
        let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            if s.x.len() != s.y.len() {
                return Err(self.err(format!(
                    "series '{}' has {} x values but {} y values",
                    s.label,
                    s.x.len(),
                    s.y.len()
                )));
            }
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if !x.is_finite()
                    || !y.is_finite()
                    || (self.log_x && x <= 0.0)
                    || (self.log_y && y <= 0.0)
                {
                    continue;
                }
                if let Some((x0, x1)) = self.x_range {
                    if x < x0 || x > x1 {
                        continue;
                    }
                }
                xs = (xs.0.min(x), xs.1.max(x));
                ys = (ys.0.min(y), ys.1.max(y));
            }
        }
        let x_range = match self.x_range {
            Some(r) => r,
            None => xs,
        };
        let y_range = match self.y_range {
            Some(r) => r,
            // A factor of padding on a log axis.
            None if self.log_y => (ys.0 / 1.5, ys.1 * 1.5),
            None => {
                let pad = ((ys.1 - ys.0) * 0.05).max(1e-9 * ys.1.abs().max(1.0));
                (ys.0 - pad, ys.1 + pad)
            }
        };
        let ok = |r: (f64, f64)| r.0.is_finite() && r.1.is_finite() && r.1 > r.0;
        if !ok(x_range)
            || !ok(y_range)
            || (self.log_x && x_range.0 <= 0.0)
            || (self.log_y && y_range.0 <= 0.0)
        {
            return Err(self.err(format!(
                "no drawable data: x range {x_range:?}, y range {y_range:?}"
            )));
        }
        Ok((x_range, y_range))
    }

    fn err(&self, message: String) -> ReportError {
        ReportError::Plot {
            figure: self.title.clone(),
            message,
        }
    }
}

/// What a cell of a region map shows: an index into [`RegionMap::categories`].
pub type Category = usize;

/// A categorical map over a rectangular grid (cell centres `x` × `y`).
#[derive(Debug, Clone, PartialEq)]
pub struct RegionMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// `cells[iy][ix]`: the category of the point (x[ix], y[iy]).
    pub cells: Vec<Vec<Category>>,
    /// (legend label, fill colour) of each category.
    pub categories: Vec<(String, RGBColor)>,
}

/// One panel of a figure.
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    Lines(LineChart),
    Regions(RegionMap),
}

/// A figure: one or more panels stacked vertically, drawn at `width` × `height` pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub panels: Vec<Panel>,
    pub width: u32,
    pub height: u32,
}

impl Figure {
    /// A single line chart at the default size.
    pub fn single(chart: LineChart) -> Self {
        Figure {
            panels: vec![Panel::Lines(chart)],
            width: 820,
            height: 520,
        }
    }

    /// Panels stacked vertically, 400 px each.
    pub fn stacked(panels: Vec<Panel>) -> Self {
        let n = panels.len().max(1) as u32;
        Figure {
            panels,
            width: 820,
            height: 400 * n,
        }
    }

    /// Renders the figure to an SVG document.
    pub fn to_svg(&self) -> Result<String> {
        if self.panels.is_empty() {
            return Err(ReportError::InvalidInput(
                "a figure needs at least one panel".into(),
            ));
        }
        let mut svg = String::new();
        {
            let root =
                SVGBackend::with_string(&mut svg, (self.width, self.height)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| plot_err("figure", e))?;
            let areas = root.split_evenly((self.panels.len(), 1));
            for (panel, area) in self.panels.iter().zip(areas.iter()) {
                match panel {
                    Panel::Lines(chart) => draw_line_chart(area, chart)?,
                    Panel::Regions(map) => draw_region_map(area, map)?,
                }
            }
            root.present().map_err(|e| plot_err("figure", e))?;
        }
        Ok(svg)
    }

    /// Renders and writes the SVG to `path`.
    pub fn write_svg(&self, path: &std::path::Path) -> Result<()> {
        let svg = self.to_svg()?;
        std::fs::write(path, svg).map_err(crate::error::io(path))
    }
}

fn plot_err(figure: &str, e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot {
        figure: figure.to_string(),
        message: e.to_string(),
    }
}

const TITLE_FONT: (&str, u32) = ("sans-serif", 20);
const LABEL_FONT: (&str, u32) = ("sans-serif", 15);

fn draw_line_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &LineChart,
) -> Result<()> {
    let ((x0, x1), (y0, y1)) = chart.ranges()?;
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&chart.title, TITLE_FONT)
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72);
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| plot_err(&chart.title, e);
    match (chart.log_x, chart.log_y) {
        (false, false) => {
            let mut ctx = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
            fill_line_chart(&mut ctx, chart, (y0, y1))
        }
        (true, false) => {
            let mut ctx = builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(e)?;
            fill_line_chart(&mut ctx, chart, (y0, y1))
        }
        (false, true) => {
            let mut ctx = builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(e)?;
            fill_line_chart(&mut ctx, chart, (y0, y1))
        }
        (true, true) => {
            let mut ctx = builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(e)?;
            fill_line_chart(&mut ctx, chart, (y0, y1))
        }
    }
}

fn fill_line_chart<'a, DB, X, Y>(
    ctx: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    chart: &LineChart,
    (y0, y1): (f64, f64),
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| plot_err(&chart.title, e);
    let x_range = ctx.x_range();
    // Compact labels on a log axis (values spanning decades would not fit).
    let log_label = |v: &f64| format!("{v:.0e}");
    let mut mesh = ctx.configure_mesh();
    if chart.log_y {
        mesh.y_label_formatter(&log_label);
    }
    mesh.x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(LABEL_FONT)
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    let guide = ShapeStyle::from(RGBColor(120, 120, 120)).stroke_width(1);
    for &x in &chart.vlines {
        ctx.draw_series(DashedLineSeries::new(vec![(x, y0), (x, y1)], 4, 4, guide))
            .map_err(e)?;
    }
    for &y in &chart.hlines {
        ctx.draw_series(DashedLineSeries::new(
            vec![(x_range.start, y), (x_range.end, y)],
            4,
            4,
            guide,
        ))
        .map_err(e)?;
    }
    let mut has_legend = false;
    for s in &chart.series {
        let color = PALETTE[s.color % PALETTE.len()];
        let points: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| (x, y))
                .filter(|(x, y)| {
                    x.is_finite()
                        && y.is_finite()
                        && (!chart.log_x || *x > 0.0)
                        && (!chart.log_y || *y > 0.0)
                })
                .collect();
        let legend_style = ShapeStyle::from(color).stroke_width(2);
        let anno = match s.stroke {
            Stroke::Solid => ctx
                .draw_series(LineSeries::new(
                    points,
                    ShapeStyle::from(color).stroke_width(2),
                ))
                .map_err(e)?,
            Stroke::Dashed => ctx
                .draw_series(DashedLineSeries::new(
                    points,
                    6,
                    4,
                    ShapeStyle::from(color).stroke_width(2),
                ))
                .map_err(e)?,
            Stroke::Markers => ctx
                .draw_series(
                    points
                        .into_iter()
                        .map(|p| Circle::new(p, 3, color.filled())),
                )
                .map_err(e)?,
        };
        if !s.label.is_empty() {
            has_legend = true;
            let label = anno.label(s.label.as_str());
            match s.stroke {
                Stroke::Markers => {
                    label.legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
                }
                // A short broken stroke reads as dashed in the legend.
                Stroke::Dashed => {
                    label.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (7, 0)], legend_style)
                            + PathElement::new(vec![(12, 0), (20, 0)], legend_style)
                    });
                }
                Stroke::Solid => {
                    label.legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], legend_style)
                    });
                }
            }
        }
    }
    for a in &chart.annotations {
        // Marker at the point, text offset by a few pixels so it does not sit on the curve.
        let text = a.text.clone();
        ctx.draw_series(std::iter::once(
            EmptyElement::at((a.x, a.y))
                + Circle::new((0, 0), 4, BLACK.filled())
                + Text::new(text, (8, 6), ("sans-serif", 14).into_font().color(&BLACK)),
        ))
        .map_err(e)?;
    }
    if has_legend {
        let position = match chart.legend {
            LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
            LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
            LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
        };
        ctx.configure_series_labels()
            .position(position)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

fn draw_region_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &RegionMap,
) -> Result<()> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| plot_err(&map.title, e);
    if map.x.is_empty() || map.y.is_empty() || map.cells.len() != map.y.len() {
        return Err(plot_err(
            &map.title,
            format!(
                "grid is {}×{} but cells has {} rows",
                map.x.len(),
                map.y.len(),
                map.cells.len()
            ),
        ));
    }
    if let Some(row) = map.cells.iter().find(|r| r.len() != map.x.len()) {
        return Err(plot_err(
            &map.title,
            format!("a row has {} cells, expected {}", row.len(), map.x.len()),
        ));
    }
    if let Some(&c) = map
        .cells
        .iter()
        .flatten()
        .find(|&&c| c >= map.categories.len())
    {
        return Err(plot_err(
            &map.title,
            format!("category {c} has no legend entry"),
        ));
    }
    // Cell edges halfway between centres, extended by half a step at both ends.
    let edges = |c: &[f64]| -> Vec<f64> {
        let n = c.len();
        let step = if n > 1 { c[1] - c[0] } else { 1.0 };
        let mut out = Vec::with_capacity(n + 1);
        out.push(c[0] - 0.5 * step);
        for i in 1..n {
            out.push(0.5 * (c[i - 1] + c[i]));
        }
        out.push(c[n - 1] + 0.5 * if n > 1 { c[n - 1] - c[n - 2] } else { 1.0 });
        out
    };
    let xe = edges(&map.x);
    let ye = edges(&map.y);
    // The legend goes in a strip on the right so that it never hides a cell.
    let (chart_area, legend_area) =
        area.split_horizontally(area.dim_in_pixel().0.saturating_sub(200));
    let mut ctx = ChartBuilder::on(&chart_area)
        .caption(&map.title, TITLE_FONT)
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
        .map_err(e)?;
    ctx.configure_mesh()
        .x_desc(map.x_label.as_str())
        .y_desc(map.y_label.as_str())
        .label_style(LABEL_FONT)
        .axis_desc_style(("sans-serif", 16))
        .disable_mesh()
        .draw()
        .map_err(e)?;
    for (iy, row) in map.cells.iter().enumerate() {
        ctx.draw_series(row.iter().enumerate().map(|(ix, &c)| {
            Rectangle::new(
                [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])],
                map.categories[c].1.filled(),
            )
        }))
        .map_err(e)?;
    }
    for (i, (label, color)) in map.categories.iter().enumerate() {
        let y = 60 + 26 * i as i32;
        legend_area
            .draw(&Rectangle::new([(8, y - 7), (24, y + 7)], color.filled()))
            .map_err(e)?;
        legend_area
            .draw(&Text::new(
                label.clone(),
                (32, y - 7),
                ("sans-serif", 14).into_font().color(&BLACK),
            ))
            .map_err(e)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_chart_svg_keeps_text_as_text() {
        let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
        let y: Vec<f64> = x.iter().map(|t| (6.0 * t).sin()).collect();
        let mut chart = LineChart::new("A sine", "time t (s)", "speed (rpm)");
        chart.series.push(Series::new(
            "sin 6t",
            x.clone(),
            y.clone(),
            Stroke::Solid,
            0,
        ));
        chart
            .series
            .push(Series::new("reference", x, y, Stroke::Dashed, 1));
        chart.vlines.push(0.5);
        let svg = Figure::single(chart).to_svg().unwrap();
        assert!(svg.starts_with("<svg"));
        for text in ["A sine", "time t (s)", "speed (rpm)", "sin 6t", "reference"] {
            assert!(
                svg.contains(&format!(">{text}<")) || svg.contains(text),
                "{text}"
            );
        }
    }

    #[test]
    fn mismatched_series_is_a_typed_error() {
        let mut chart = LineChart::new("bad", "x", "y");
        chart.series.push(Series::new(
            "s",
            vec![1.0, 2.0],
            vec![1.0],
            Stroke::Solid,
            0,
        ));
        let err = Figure::single(chart).to_svg().unwrap_err();
        assert!(
            err.to_string().contains("2 x values but 1 y values"),
            "{err}"
        );
    }

    #[test]
    fn region_map_rejects_unknown_category() {
        let map = RegionMap {
            title: "r".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x: vec![1.0, 2.0],
            y: vec![1.0],
            cells: vec![vec![0, 2]],
            categories: vec![("a".into(), PALETTE[0]), ("b".into(), PALETTE[1])],
        };
        let err = Figure::stacked(vec![Panel::Regions(map)])
            .to_svg()
            .unwrap_err();
        assert!(err.to_string().contains("category 2"), "{err}");
    }
}
