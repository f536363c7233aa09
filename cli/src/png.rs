//! PNG plots of a run, drawn with plotters: a colour map of values over a rotor disk and line
//! charts (radial distributions, convergence histories). The font (DejaVu Sans) is compiled
//! in, so plots render on machines without system fonts. [`Png`] is the case runner's
//! [`Plotter`].

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use vbm::math::Real;
use vbm_case::report::{DiskMap, LineChart, Plotter, Series, TiltMarker};
use vbm_case::{Error, Result};

/// The PNG plotter of the `vbm` program.
pub struct Png;

impl Plotter for Png {
    fn extension(&self) -> &str {
        "png"
    }

    fn line_chart(&self, path: &Path, chart: &LineChart) -> Result<()> {
        let LineChart {
            title,
            x_label,
            y_label,
            series,
            log_y,
        } = *chart;
        line_chart(path, title, x_label, y_label, series, log_y)
    }

    fn disk_map(&self, path: &Path, map: &DiskMap) -> Result<()> {
        let size = (map.radius, map.marker);
        disk_map(path, map.title, map.quantity, map.points, size, map.tilt)
    }
}

/// Size of every plot [pixels].
pub const PLOT_SIZE: (u32, u32) = (900, 700);

const FONT: &str = "sans-serif";
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn register_font(path: &Path) -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Error::Plot {
            path: path.to_path_buf(),
            message: "the bundled plot font could not be loaded".into(),
        })
    }
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// A line chart of `series`; `log_y` plots |y| on a logarithmic axis (zeros left out).
fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
) -> Result<()> {
    register_font(path)?;
    let err = |e| plot_error(path, e);
    let points = || {
        series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| drawable(p, log_y)))
    };
    let (mut x0, mut x1, mut y0, mut y1) = (
        Real::INFINITY,
        Real::NEG_INFINITY,
        Real::INFINITY,
        Real::NEG_INFINITY,
    );
    for &(x, y) in points() {
        let y = if log_y { y.abs() } else { y };
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 1.0, 10.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let root = BitMapBackend::new(path, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, (FONT, 26))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(90);
    if log_y {
        let (lo, hi) = (y0.max(1e-300) / 2.0, (y1 * 2.0).max(y0 * 10.0));
        let mut chart = builder
            .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT, 16))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err)?;
        draw_curves(&mut chart, series, log_y, path)?;
    } else {
        let pad = 0.05 * (y1 - y0).max(1e-12 * y1.abs().max(1.0));
        let mut chart = builder
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT, 16))
            .draw()
            .map_err(err)?;
        draw_curves(&mut chart, series, log_y, path)?;
    }
    root.present().map_err(err)
}

/// The curves of a line chart (|y| on a logarithmic axis, non-finite points and, on a
/// logarithmic axis, zeros left out) and their legend.
fn draw_curves<'a, DB, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    series: &[Series],
    log_y: bool,
    path: &Path,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = Real>,
{
    let err = |e| plot_error(path, e);
    for (k, s) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let points = s.points.iter().filter(|p| drawable(p, log_y));
        let points = points.map(|&(x, y)| (x, if log_y { y.abs() } else { y }));
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(err)?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour));
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 16))
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()
        .map_err(err)
}

/// Whether a point can be drawn: finite, and non-zero on a logarithmic axis.
fn drawable(&(x, y): &(Real, Real), log_y: bool) -> bool {
    x.is_finite() && y.is_finite() && (!log_y || y.abs() > 0.0)
}

/// A colour map of `values` at disk points (x′, y′) [m] (x′ toward ψ = 0) of a disk of radius
/// `radius`, drawn as squares of side `marker` [m], with a colour bar and, if given, the
/// tip-path plane's tilt.
fn disk_map(
    path: &Path,
    title: &str,
    quantity: &str,
    points: &[(Real, Real, Real)],
    (radius, marker): (Real, Real),
    tilt: Option<&TiltMarker>,
) -> Result<()> {
    register_font(path)?;
    let err = |e| plot_error(path, e);
    let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
    for &(_, _, v) in points.iter().filter(|p| p.2.is_finite()) {
        (lo, hi) = (lo.min(v), hi.max(v));
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi <= lo {
        hi = lo + 1e-12 * lo.abs().max(1.0);
    }
    let root = BitMapBackend::new(path, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (map_area, bar_area) = root.split_horizontally(PLOT_SIZE.0 - 160);
    let extent = 1.05 * radius;
    let mut chart = ChartBuilder::on(&map_area)
        .caption(title, (FONT, 26))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(-extent..extent, -extent..extent)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x' [m] (ψ = 0)")
        .y_desc("y' [m] (ψ = 90°)")
        .label_style((FONT, 16))
        .disable_mesh()
        .draw()
        .map_err(err)?;
    let half = 0.5 * marker;
    chart
        .draw_series(points.iter().filter(|p| p.2.is_finite()).map(|&(x, y, v)| {
            let colour = ViridisRGB.get_color_normalized(v, lo, hi);
            Rectangle::new(
                [(x - half, y - half), (x + half, y + half)],
                colour.filled(),
            )
        }))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Circle::new((0.0, 0.0), 2, BLACK.filled())))
        .map_err(err)?;
    if let Some(t) = tilt {
        let end = (radius * t.direction.0, radius * t.direction.1);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(0.0, 0.0), end],
                RED.stroke_width(3),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                t.label.clone(),
                (-extent, extent),
                (FONT, 18).into_font().color(&RED),
            )))
            .map_err(err)?;
    }
    let steps = 100;
    let mut bar = ChartBuilder::on(&bar_area)
        .margin_top(60)
        .margin_bottom(70)
        .margin_right(10)
        .y_label_area_size(90)
        .caption(quantity, (FONT, 16))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    bar.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .label_style((FONT, 14))
        .draw()
        .map_err(err)?;
    let dv = (hi - lo) / steps as Real;
    bar.draw_series((0..steps).map(|k| {
        let v = lo + (k as Real + 0.5) * dv;
        let colour = ViridisRGB.get_color_normalized(v, lo, hi);
        Rectangle::new(
            [(0.0, lo + k as Real * dv), (1.0, lo + (k + 1) as Real * dv)],
            colour.filled(),
        )
    }))
    .map_err(err)?;
    root.present().map_err(err)
}
