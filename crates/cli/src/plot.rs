//! Figures as SVG and PNG with plotters. The font (DejaVu Sans, shipped in `assets/`) is
//! embedded in the binary, so no system font is needed.

use anyhow::{anyhow, Result};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        )
        .map_err(|_| ())
        .expect("the embedded font is valid");
    });
}

/// A theory line.
#[derive(Debug, Clone)]
pub struct Line {
    /// The series, as the figure's CSV names it (the legend adds the case).
    pub series: String,
    pub label: String,
    pub color: RGBColor,
    /// Dashed (the paper's Case I) or solid (Case II).
    pub dashed: bool,
    pub points: Vec<(f64, f64)>,
}

/// A simulation point with its error bar.
#[derive(Debug, Clone)]
pub struct Marker {
    pub color: RGBColor,
    /// Filled: Case II; open: Case I.
    pub filled: bool,
    /// Triangle: MD; square: DSMC.
    pub triangle: bool,
    pub x: f64,
    pub y: f64,
    pub err: f64,
}

/// One figure.
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    pub lines: Vec<Line>,
    pub markers: Vec<Marker>,
    /// The legend of a kind of simulation point: (triangle, filled) to its text.
    pub marker_legend: fn(bool, bool) -> String,
}

/// The paper's legend of a simulation point: MD (triangle) or DSMC, Case II (filled) or I.
pub fn paper_legend(triangle: bool, filled: bool) -> String {
    format!(
        "{}, Case {}",
        if triangle { "MD" } else { "DSMC" },
        if filled { "II" } else { "I" }
    )
}

impl Figure {
    /// Every plotted point (theory lines and simulation points), in data coordinates.
    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.lines
            .iter()
            .flat_map(|l| l.points.iter().copied())
            .chain(self.markers.iter().map(|m| (m.x, m.y)))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    }

    /// The axis ranges: the data with a margin of 5% (of the decades on a log axis).
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let span = |v: Vec<f64>| {
            // Finite values only (a point at x = 0 has no place on a log axis).
            let finite = || v.iter().copied().filter(|x| x.is_finite());
            let lo = finite().fold(f64::INFINITY, f64::min);
            let hi = finite().fold(f64::NEG_INFINITY, f64::max);
            let pad = 0.05 * (hi - lo).max(1e-9);
            (lo - pad, hi + pad)
        };
        let xs: Vec<f64> = self.points().map(|p| p.0).collect();
        let ys = self
            .points()
            .map(|p| p.1)
            .chain(self.markers.iter().flat_map(|m| [m.y - m.err, m.y + m.err]))
            .collect();
        let x = if self.x_log {
            let (lo, hi) = span(xs.iter().map(|x| x.log10()).collect());
            (10f64.powf(lo), 10f64.powf(hi))
        } else {
            span(xs)
        };
        (x, span(ys))
    }

    /// The corner of the plot where the legend hides the fewest points (each simulation point
    /// counts as ten points of a line): the corner boxes are 40% of the width and 35% of the
    /// height.
    fn legend_corner(&self) -> SeriesLabelPosition {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let fraction = |x: f64| {
            if self.x_log {
                (x / x0).ln() / (x1 / x0).ln()
            } else {
                (x - x0) / (x1 - x0)
            }
        };
        let weight = |x: f64, y: f64, right: bool, top: bool| {
            let (fx, fy) = (fraction(x), (y - y0) / (y1 - y0));
            let inside_x = if right { fx > 0.6 } else { fx < 0.4 };
            let inside_y = if top { fy > 0.65 } else { fy < 0.35 };
            usize::from(inside_x && inside_y)
        };
        let corners = [
            (SeriesLabelPosition::UpperRight, true, true),
            (SeriesLabelPosition::UpperLeft, false, true),
            (SeriesLabelPosition::LowerRight, true, false),
            (SeriesLabelPosition::LowerLeft, false, false),
        ];
        let hidden = |&(_, right, top): &(SeriesLabelPosition, bool, bool)| {
            let on_lines: usize = self
                .lines
                .iter()
                .flat_map(|l| &l.points)
                .map(|&(x, y)| weight(x, y, right, top))
                .sum();
            let on_markers: usize = self.markers.iter().map(|m| weight(m.x, m.y, right, top)).sum();
            on_lines + 10 * on_markers
        };
        // The first of the emptiest corners.
        let best = corners.iter().min_by_key(|c| hidden(c)).expect("four corners");
        best.0.clone()
    }

    /// The kinds of simulation point shown, for the legend: (MD?, Case II?).
    fn marker_kinds(&self) -> Vec<(bool, bool)> {
        let mut kinds: Vec<(bool, bool)> = self.markers.iter().map(|m| (m.triangle, m.filled)).collect();
        kinds.sort();
        kinds.dedup();
        kinds
    }
}

/// Write the figure as `stem.svg` and `stem.png`.
pub fn write(fig: &Figure, stem: &Path) -> Result<()> {
    register_font();
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    draw(SVGBackend::new(&svg, (800, 600)).into_drawing_area(), fig).map_err(|e| anyhow!("{}: {e}", svg.display()))?;
    draw(BitMapBackend::new(&png, (800, 600)).into_drawing_area(), fig)
        .map_err(|e| anyhow!("{}: {e}", png.display()))?;
    Ok(())
}

/// A tick label: at most 4 decimals (exponent form below 1e-4), no trailing zeros, and "0"
/// (not "-0") for a tick at zero, which the axis's arithmetic may put at −1e-17.
fn tick(v: f64) -> String {
    let trim = |text: &str| text.trim_end_matches('0').trim_end_matches('.').to_string();
    if v.abs() < 1e-12 {
        "0".into()
    } else if v.abs() < 1e-4 {
        let text = format!("{v:.2e}");
        let (mantissa, exponent) = text.split_once('e').expect("exponent form");
        format!("{}e{exponent}", trim(mantissa))
    } else {
        trim(&format!("{v:.4}"))
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let ((x0, x1), (y0, y1)) = fig.ranges();
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&fig.title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60);
    if fig.x_log {
        // Base 2: ticks at the powers of two of the paper's mass and diameter ratios.
        plot_on(builder.build_cartesian_2d((x0..x1).log_scale().base(2.0), y0..y1)?, fig)?;
    } else {
        plot_on(builder.build_cartesian_2d(x0..x1, y0..y1)?, fig)?;
    }
    root.present()
}

/// Axes, theory lines, simulation points with error bars, and the legend (the lines, then
/// the kinds of point).
fn plot_on<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64> + ValueFormatter<f64>>(
    mut chart: ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>,
    fig: &Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_mesh()
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    for line in &fig.lines {
        let pts: Vec<(f64, f64)> = line.points.iter().copied().filter(|p| p.1.is_finite()).collect();
        let style = line.color.stroke_width(2);
        let series = if line.dashed {
            chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?
        } else {
            chart.draw_series(LineSeries::new(pts, style))?
        };
        let (color, dashed) = (line.color, line.dashed);
        series.label(line.label.as_str()).legend(move |(x, y)| {
            let end = if dashed { x + 10 } else { x + 20 };
            PathElement::new(vec![(x, y), (end, y)], color.stroke_width(2))
        });
    }
    for m in &fig.markers {
        if m.err.is_finite() && m.err > 0.0 {
            chart.draw_series(std::iter::once(ErrorBar::new_vertical(
                m.x,
                m.y - m.err,
                m.y,
                m.y + m.err,
                m.color.stroke_width(1),
                8,
            )))?;
        }
        // A triangle for MD, a square for DSMC (open for Case I: plotters' own triangle marker
        // is always filled, so the triangle is a polygon or its outline).
        let (at, style) = ((m.x, m.y), symbol_style(m.filled, m.color));
        if m.triangle && m.filled {
            chart.draw_series(std::iter::once(
                EmptyElement::at(at) + Polygon::new(TRIANGLE.to_vec(), style),
            ))?;
        } else if m.triangle {
            chart.draw_series(std::iter::once(
                EmptyElement::at(at) + PathElement::new(outline(), style),
            ))?;
        } else {
            chart.draw_series(std::iter::once(
                EmptyElement::at(at) + Rectangle::new([(-5, -5), (5, 5)], style),
            ))?;
        }
    }
    for (triangle, filled) in fig.marker_kinds() {
        let label = (fig.marker_legend)(triangle, filled);
        let style = symbol_style(filled, BLACK);
        let entry = chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(label);
        if triangle && filled {
            entry.legend(move |(x, y)| EmptyElement::at((x + 10, y)) + Polygon::new(TRIANGLE.to_vec(), style));
        } else if triangle {
            entry.legend(move |(x, y)| EmptyElement::at((x + 10, y)) + PathElement::new(outline(), style));
        } else {
            entry.legend(move |(x, y)| EmptyElement::at((x + 10, y)) + Rectangle::new([(-5, -5), (5, 5)], style));
        }
    }
    chart
        .configure_series_labels()
        .position(fig.legend_corner())
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

/// The MD symbol's corners, in pixels about its point (apex up).
const TRIANGLE: [(i32, i32); 3] = [(0, -8), (7, 5), (-7, 5)];

/// The open MD symbol: the triangle's outline, closed.
fn outline() -> Vec<(i32, i32)> {
    TRIANGLE.iter().chain(&TRIANGLE[..1]).copied().collect()
}

/// The style of a simulation point's symbol: filled for Case II, open for Case I.
fn symbol_style(filled: bool, color: RGBColor) -> ShapeStyle {
    if filled {
        color.filled()
    } else {
        color.stroke_width(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_svg_and_png() {
        let dir = std::env::temp_dir().join(format!("granseg-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fig = Figure {
            title: "test".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_log: true,
            lines: vec![Line {
                series: "a".into(),
                label: "a, case I".into(),
                color: BLUE,
                dashed: true,
                points: vec![(0.1, 1.0), (10.0, 2.0)],
            }],
            markers: vec![Marker {
                color: RED,
                filled: true,
                triangle: false,
                x: 1.0,
                y: 1.5,
                err: 0.1,
            }],
            marker_legend: paper_legend,
        };
        write(&fig, &dir.join("f")).unwrap();
        let svg = std::fs::read_to_string(dir.join("f.svg")).unwrap();
        assert!(svg.contains("<svg"));
        assert!(std::fs::metadata(dir.join("f.png")).unwrap().len() > 1000);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_legend_goes_where_it_hides_the_fewest_points() {
        // A rising line crosses the lower left and upper right, a point sits upper right:
        // the upper left is the first empty corner.
        let fig = Figure {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_log: false,
            lines: vec![Line {
                series: "a".into(),
                label: "a, case I".into(),
                color: BLUE,
                dashed: true,
                points: (0..=20).map(|i| (f64::from(i) / 20.0, f64::from(i) / 20.0)).collect(),
            }],
            markers: vec![Marker {
                color: RED,
                filled: true,
                triangle: false,
                x: 0.9,
                y: 0.95,
                err: 0.01,
            }],
            marker_legend: paper_legend,
        };
        assert!(matches!(fig.legend_corner(), SeriesLabelPosition::UpperLeft));
        let falling = Figure {
            lines: vec![Line {
                points: (0..=20)
                    .map(|i| (f64::from(i) / 20.0, 1.0 - f64::from(i) / 20.0))
                    .collect(),
                ..fig.lines[0].clone()
            }],
            markers: vec![],
            ..fig.clone()
        };
        assert!(matches!(falling.legend_corner(), SeriesLabelPosition::UpperRight));
        // A line along the top (8 of its points in each upper corner) and one simulation point
        // lower left, which weighs ten points of a line: the lower right is the emptiest.
        let top = Figure {
            lines: vec![Line {
                points: (0..=20)
                    .map(|i| (f64::from(i) / 20.0, 1.0))
                    .chain([(0.5, 0.0)])
                    .collect(),
                ..fig.lines[0].clone()
            }],
            markers: vec![Marker {
                x: 0.1,
                y: 0.1,
                ..fig.markers[0].clone()
            }],
            ..fig.clone()
        };
        assert!(matches!(top.legend_corner(), SeriesLabelPosition::LowerRight));
    }

    #[test]
    fn ticks_are_short_and_never_minus_zero() {
        assert_eq!(tick(-1e-17), "0");
        assert_eq!(tick(0.125), "0.125");
        assert_eq!(tick(2.0), "2");
        assert_eq!(tick(-0.2), "-0.2");
        assert_eq!(tick(1.2e3), "1200");
        assert_eq!(tick(0.0625), "0.0625");
        assert_eq!(tick(-0.005), "-0.005");
        assert_eq!(tick(5e-5), "5e-5");
        assert_eq!(tick(2.5e-6), "2.5e-6");
    }
}
