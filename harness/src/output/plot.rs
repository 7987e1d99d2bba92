//! Plots like the paper's: a [`Figure`] of [`Series`] (dots, lines or both) on linear or
//! log axes, saved as PNG or SVG by the file's extension. The experiments build their
//! figures (Fig. 5a, 6a, …) from these.
//!
//! Text is drawn with DejaVu Sans from the `dejavu` crate, registered with plotters'
//! `ab_glyph` renderer at first use: no system font is needed, so `--plot` works on a
//! fresh machine.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::OutputError;

/// Image size in pixels (PNG) or user units (SVG).
const SIZE: (u32, u32) = (960, 680);

/// The font family name the plots ask for.
const FONT: &str = "sans-serif";

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A polyline.
    Line,
    /// Small circles (Monte Carlo estimates).
    Dots,
    /// A polyline with circles at the points.
    LineDots,
}

/// One series of an x–y plot.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points; those with a non-positive coordinate on a log axis are left out.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Drawing style.
    pub mark: Mark,
}

/// An x–y plot with optional log axes.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Caption.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Log-scale x axis.
    pub x_log: bool,
    /// Log-scale y axis.
    pub y_log: bool,
    /// The series.
    pub series: Vec<Series>,
    /// Where the legend goes (a corner the data leave empty).
    pub legend: SeriesLabelPosition,
}

/// The output format of a plot file, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.png`
    Png,
    /// `.svg`
    Svg,
}

/// The format of `path` by its extension (case-insensitive).
///
/// # Errors
/// A one-line message if the extension is neither `png` nor `svg`.
pub fn format_of(path: &Path) -> Result<Format, OutputError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(OutputError::Invalid(format!(
            "invalid plot file {}: expected a name ending in .png or .svg",
            path.display()
        ))),
    }
}

/// Registers the bundled font once.
fn ensure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err("cannot load the bundled DejaVu Sans font".to_string())
    }
}

/// Writes `figure` to `path` (PNG or SVG by extension), creating its directory, atomically
/// ([`super::write_atomic`]).
///
/// # Errors
/// A one-line message: a bad extension, an unwritable file, or a drawing failure.
pub fn save(path: &Path, figure: &Figure) -> Result<(), OutputError> {
    let format = format_of(path)?;
    ensure_font().map_err(OutputError::Write)?;
    let failed = |e: String| OutputError::Write(format!("cannot draw {}: {e}", path.display()));
    // Drawn in memory and written atomically (a temporary name, then renamed), so a
    // crash or a full disk never leaves a half-written plot under its name.
    match format {
        Format::Png => {
            let mut rgb = vec![0_u8; SIZE.0 as usize * SIZE.1 as usize * 3];
            draw(
                BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area(),
                figure,
            )
            .map_err(failed)?;
            super::image::write_png_bytes(path, SIZE.0, SIZE.1, rgb)
        }
        Format::Svg => {
            let mut svg = String::new();
            draw(
                SVGBackend::with_string(&mut svg, SIZE).into_drawing_area(),
                figure,
            )
            .map_err(failed)?;
            super::write_atomic(path, svg.as_bytes())
        }
    }
}

/// The range of the kept coordinates, padded (multiplicatively on a log axis).
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return if log { (1e-6, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        if hi <= lo {
            return (lo / 10.0, hi * 10.0);
        }
        (lo / 1.5, hi * 1.5)
    } else {
        if hi <= lo {
            return (lo - 1.0, hi + 1.0);
        }
        // Ring centres start at Δr/2: show the axis from 0.
        if lo > 0.0 && lo < 0.1 * hi {
            return (0.0, hi);
        }
        (lo, hi)
    }
}

/// Whether a point can be drawn on the figure's axes.
fn drawable(figure: &Figure, (x, y): (f64, f64)) -> bool {
    x.is_finite() && y.is_finite() && (!figure.x_log || x > 0.0) && (!figure.y_log || y > 0.0)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let kept = |f: fn(&(f64, f64)) -> f64| {
        figure
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|&p| drawable(figure, p))
            .map(move |p| f(&p))
            .collect::<Vec<f64>>()
    };
    let (x0, x1) = range(kept(|p| p.0).into_iter(), figure.x_log);
    let (y0, y1) = range(kept(|p| p.1).into_iter(), figure.y_log);
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&figure.title, (FONT, 24))
        .margin(18)
        .x_label_area_size(50)
        .y_label_area_size(80);
    match (figure.x_log, figure.y_log) {
        (false, false) => fill(&root, &mut builder, x0..x1, y0..y1, figure),
        (false, true) => fill(&root, &mut builder, x0..x1, (y0..y1).log_scale(), figure),
        (true, false) => fill(&root, &mut builder, (x0..x1).log_scale(), y0..y1, figure),
        (true, true) => fill(
            &root,
            &mut builder,
            (x0..x1).log_scale(),
            (y0..y1).log_scale(),
            figure,
        ),
    }
}

/// A tick label: plain for moderate magnitudes, scientific otherwise.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".to_string()
    } else if (1e-2..=1e5).contains(&a) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}

fn fill<DB, X, Y>(
    root: &DrawingArea<DB, Shift>,
    builder: &mut ChartBuilder<'_, '_, DB>,
    x: X,
    y: Y,
    figure: &Figure,
) -> Result<(), String>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = builder
        .build_cartesian_2d(x, y)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(figure.x_label.as_str())
        .y_desc(figure.y_label.as_str())
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(|e| e.to_string())?;
    for series in &figure.series {
        let points: Vec<(f64, f64)> = series
            .points
            .iter()
            .copied()
            .filter(|&p| drawable(figure, p))
            .collect();
        let color = series.color;
        let line_style = ShapeStyle::from(color).stroke_width(2);
        let anchor = match series.mark {
            Mark::Line | Mark::LineDots => {
                if series.mark == Mark::LineDots {
                    chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))
                        .map_err(|e| e.to_string())?;
                }
                chart
                    .draw_series(LineSeries::new(points.clone(), line_style))
                    .map_err(|e| e.to_string())?
            }
            Mark::Dots => chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 2, color.filled())))
                .map_err(|e| e.to_string())?,
        };
        match series.mark {
            Mark::Dots => anchor
                .label(series.label.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled())),
            _ => anchor
                .label(series.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line_style)),
        };
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(figure.legend.clone())
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_choose_the_format() {
        assert_eq!(format_of(Path::new("out/a.png")), Ok(Format::Png));
        assert_eq!(format_of(Path::new("a.SVG")), Ok(Format::Svg));
        assert!(format_of(Path::new("a.jpg")).is_err());
        assert!(format_of(Path::new("a")).is_err());
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(1e-5), "1e-5");
    }
}
