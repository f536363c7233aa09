//! What a run shows beyond its tables: a progress display and plots. The case runner computes
//! what to draw (curves, disk maps) and hands it to a [`Plotter`]; the `vbm` program draws
//! PNGs with its own, the Python package passes none (its users plot with matplotlib from the
//! tables). Without a plotter no PNG is written and none is listed in the summary.

use std::path::{Path, PathBuf};

use vbm::math::Real;

use crate::error::Result;

/// One curve of a line chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Points (x, y).
    pub points: Vec<(Real, Real)>,
}

/// A line chart: title, axis labels, curves; `log_y` plots |y| on a logarithmic axis.
#[derive(Clone, Debug, PartialEq)]
pub struct LineChart<'a> {
    /// Title.
    pub title: &'a str,
    /// Label of the x axis.
    pub x_label: &'a str,
    /// Label of the y axis.
    pub y_label: &'a str,
    /// The curves.
    pub series: &'a [Series],
    /// |y| on a logarithmic axis (zeros left out).
    pub log_y: bool,
}

/// The tip-path plane's tilt drawn on a disk map: a line from the hub to the disk edge toward
/// the blade's highest point (x′, y′ of a unit vector), and a label.
#[derive(Clone, Debug, PartialEq)]
pub struct TiltMarker {
    /// Direction of the highest point in the map's (x′, y′).
    pub direction: (Real, Real),
    /// Text at the line's end, e.g. "tip-path plane up 2.10°".
    pub label: String,
}

/// A colour map of a value at disk points (x′, y′) \[m] (x′ toward ψ = 0) of a disk of radius
/// `radius`, drawn as squares of side `marker` \[m], with the tip-path plane's tilt if given.
#[derive(Clone, Debug, PartialEq)]
pub struct DiskMap<'a> {
    /// Title.
    pub title: &'a str,
    /// The quantity and its unit, for the colour bar.
    pub quantity: &'a str,
    /// Points (x′, y′, value).
    pub points: &'a [(Real, Real, Real)],
    /// Disk radius \[m].
    pub radius: Real,
    /// Side of each point's square \[m].
    pub marker: Real,
    /// The tip-path plane's tilt, if any.
    pub tilt: Option<&'a TiltMarker>,
}

/// Draws the plots of a run into image files.
pub trait Plotter: Sync {
    /// The file name extension of the images (`png`).
    fn extension(&self) -> &str;
    /// Draws `chart` into `path`.
    fn line_chart(&self, path: &Path, chart: &LineChart) -> Result<()>;
    /// Draws `map` into `path`.
    fn disk_map(&self, path: &Path, map: &DiskMap) -> Result<()>;
}

/// Shows how a long run (the built-in solver's iterations) is going.
pub trait Progress: Sync {
    /// A run of `total` iterations starts.
    fn start(&self, total: u64);
    /// Iteration `position` is done; `message` tells how it stands.
    fn update(&self, position: u64, message: &str);
    /// Status lines between runs (a grid study's next grid).
    fn note(&self, message: &str);
    /// The run is over.
    fn finish(&self);
}

/// Tells a run to stop early (Ctrl-C, a batch system's SIGTERM before its time limit). A run
/// asks once per iteration or time step; it then writes what it has, with its checkpoint,
/// marked interrupted.
pub trait Interrupt: Sync {
    /// True once the run should stop.
    fn requested(&self) -> bool;
}

/// What a run draws and shows, and whether it is asked to stop: all optional.
#[derive(Clone, Copy, Default)]
pub struct Report<'a> {
    /// Draws the plots (none: no images).
    pub plotter: Option<&'a dyn Plotter>,
    /// Shows the progress (none: quiet).
    pub progress: Option<&'a dyn Progress>,
    /// Asks the run to stop (none: it runs to its end).
    pub interrupt: Option<&'a dyn Interrupt>,
}

impl Report<'_> {
    /// Quiet, no plots, never interrupted.
    pub const NONE: Report<'static> = Report {
        plotter: None,
        progress: None,
        interrupt: None,
    };

    /// True if the run has been asked to stop.
    pub fn interrupted(&self) -> bool {
        self.interrupt.is_some_and(|i| i.requested())
    }

    /// The same report without its plotter (for the output sets written on the way).
    pub fn without_plots(&self) -> Self {
        Report {
            plotter: None,
            ..*self
        }
    }

    /// Draws `chart` into `dir/<stem>.<ext>` if there is a plotter; the file written, if any.
    pub fn line_chart(&self, dir: &Path, stem: &str, chart: &LineChart) -> Result<Option<PathBuf>> {
        let Some(plotter) = self.plotter else {
            return Ok(None);
        };
        let path = dir.join(format!("{stem}.{}", plotter.extension()));
        plotter.line_chart(&path, chart)?;
        Ok(Some(path))
    }

    /// Draws `map` into `dir/<stem>.<ext>` if there is a plotter; the file written, if any.
    pub fn disk_map(&self, dir: &Path, stem: &str, map: &DiskMap) -> Result<Option<PathBuf>> {
        let Some(plotter) = self.plotter else {
            return Ok(None);
        };
        let path = dir.join(format!("{stem}.{}", plotter.extension()));
        plotter.disk_map(&path, map)?;
        Ok(Some(path))
    }

    /// Starts a progress display of `total` steps.
    pub fn start(&self, total: u64) {
        if let Some(p) = self.progress {
            p.start(total);
        }
    }

    /// Moves the progress display to `position`; `message` is only formatted when shown.
    pub fn update(&self, position: u64, message: impl FnOnce() -> String) {
        if let Some(p) = self.progress {
            p.update(position, &message());
        }
    }

    /// A status line, if progress is shown.
    pub fn note(&self, message: impl FnOnce() -> String) {
        if let Some(p) = self.progress {
            p.note(&message());
        }
    }

    /// Ends the progress display.
    pub fn finish(&self) {
        if let Some(p) = self.progress {
            p.finish();
        }
    }
}
