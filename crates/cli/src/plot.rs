//! Figures as SVG and PNG with plotters. The font (DejaVu Sans, shipped in `assets/`) is
//! embedded in the binary, so no system font is needed.

use anyhow::{anyhow, Result};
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
    pub label: String,
    pub color: RGBColor,
    /// Dashed: Case I; solid: Case II (the paper's convention).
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
}

impl Figure {
    fn x(&self, x: f64) -> f64 {
        if self.x_log {
            x.log10()
        } else {
            x
        }
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let xs = self
            .lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.0))
            .chain(self.markers.iter().map(|m| m.x));
        let ys = self
            .lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1))
            .chain(self.markers.iter().flat_map(|m| [m.y - m.err, m.y + m.err]));
        let span = |v: Vec<f64>| {
            let lo = v
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(f64::INFINITY, f64::min);
            let hi = v
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            let pad = 0.05 * (hi - lo).max(1e-9);
            (lo - pad, hi + pad)
        };
        (span(xs.map(|x| self.x(x)).collect()), span(ys.collect()))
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

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let ((x0, x1), (y0, y1)) = fig.ranges();
    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let log = fig.x_log;
    chart
        .configure_mesh()
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .x_label_formatter(&|v| {
            if log {
                format!("{:.3}", 10f64.powf(*v))
            } else {
                format!("{v:.2}")
            }
        })
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    for line in &fig.lines {
        let pts: Vec<(f64, f64)> = line
            .points
            .iter()
            .filter(|p| p.1.is_finite())
            .map(|&(x, y)| (fig.x(x), y))
            .collect();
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
        let (x, style) = (
            fig.x(m.x),
            if m.filled {
                m.color.filled()
            } else {
                m.color.stroke_width(2)
            },
        );
        if m.err.is_finite() && m.err > 0.0 {
            chart.draw_series(std::iter::once(ErrorBar::new_vertical(
                x,
                m.y - m.err,
                m.y,
                m.y + m.err,
                m.color.stroke_width(1),
                8,
            )))?;
        }
        if m.triangle {
            chart.draw_series(std::iter::once(TriangleMarker::new((x, m.y), 7, style)))?;
        } else {
            chart.draw_series(std::iter::once(
                EmptyElement::at((x, m.y)) + Rectangle::new([(-5, -5), (5, 5)], style),
            ))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    root.present()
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
                label: "a".into(),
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
        };
        write(&fig, &dir.join("f")).unwrap();
        let svg = std::fs::read_to_string(dir.join("f.svg")).unwrap();
        assert!(svg.contains("<svg"));
        assert!(std::fs::metadata(dir.join("f.png")).unwrap().len() > 1000);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
