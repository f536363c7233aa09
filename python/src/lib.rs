//! `vbm._vbm`: the Python extension of vbm, a thin layer over the library's public API (and
//! the `vbm-case` case runner). Arrays arrive flat, float64 and C-contiguous (the Python package
//! `vbm` checks shapes and converts); every long call releases the GIL; every vbm error becomes
//! the exception class of its kind from `vbm.errors`, with vbm's message.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use vbm::config::Source;
use vbm::rotor::{Flapping, Pitch};
use vbm::Model as RustModel;

/// A vbm error as the `vbm.errors` exception of its kind ([`vbm::ErrorKind::exception`]),
/// with the host cell it is in as the exception's `cell` where known.
fn raise(py: Python<'_>, error: &vbm::Error) -> PyErr {
    let cell = error.call_error().and_then(|c| c.cell);
    exception(py, error.kind().exception(), error.to_string(), cell)
}

/// The exception `class` of `vbm.errors` carrying `message` (and `cell`, if any).
fn exception(py: Python<'_>, class: &str, message: String, cell: Option<usize>) -> PyErr {
    match py
        .import("vbm.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|class| class.call1((message.clone(),)))
    {
        Ok(instance) => {
            let _ = instance.setattr("cell", cell);
            PyErr::from_value(instance)
        }
        Err(_) => PyRuntimeError::new_err(message),
    }
}

/// An error of the case runner as a `vbm.errors` exception.
fn raise_run(py: Python<'_>, error: &vbm_case::Error) -> PyErr {
    match error {
        vbm_case::Error::Model(e) => raise(py, e),
        other => exception(py, other.kind().exception(), other.to_string(), None),
    }
}

/// The values of a float64 array (C-contiguous: the Python layer makes sure).
fn values<'a>(array: &'a PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    array.as_slice().map_err(|_| {
        PyRuntimeError::new_err(format!(
            "{what}: the array is not contiguous (vbm converts it first)"
        ))
    })
}

/// The values of an index array.
fn indices(array: &PyReadonlyArray1<'_, u64>, what: &str) -> PyResult<Vec<usize>> {
    let slice = array.as_slice().map_err(|_| {
        PyRuntimeError::new_err(format!(
            "{what}: the array is not contiguous (vbm converts it first)"
        ))
    })?;
    Ok(slice.iter().map(|&i| i as usize).collect())
}

/// The sources and, if asked for, the implicit coefficients of one evaluation.
type Sources<'py> = (Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray1<f64>>>);

/// Rotors, the host's cells and the evaluation of their sources (`vbm::Model`).
#[pyclass(module = "vbm._vbm")]
struct Model {
    inner: RustModel,
    /// The first exception a Python reduction raised since the last call.
    reduction_error: Arc<Mutex<Option<PyErr>>>,
}

impl Model {
    fn new(inner: RustModel) -> Self {
        Model {
            inner,
            reduction_error: Arc::new(Mutex::new(None)),
        }
    }

    /// `f` on the model with the GIL released; a vbm error, or an exception the host's
    /// reduction raised meanwhile, becomes the Python exception.
    fn run<T: Send>(
        &mut self,
        py: Python<'_>,
        f: impl FnOnce(&mut RustModel) -> vbm::Result<T> + Send,
    ) -> PyResult<T> {
        let inner = &mut self.inner;
        let result = py.detach(|| f(inner));
        if let Some(e) = self.reduction_error.lock().ok().and_then(|mut e| e.take()) {
            return Err(e);
        }
        result.map_err(|e| raise(py, &e))
    }
}

#[pymethods]
impl Model {
    #[staticmethod]
    #[pyo3(signature = (path, threads=None))]
    fn from_file(py: Python<'_>, path: PathBuf, threads: Option<usize>) -> PyResult<Self> {
        py.detach(|| RustModel::from_file(&path, threads))
            .map(Model::new)
            .map_err(|e| raise(py, &e))
    }

    #[staticmethod]
    #[pyo3(signature = (text, base_dir, threads=None))]
    fn from_json(
        py: Python<'_>,
        text: &str,
        base_dir: PathBuf,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        py.detach(|| RustModel::from_json(text, &base_dir, threads))
            .map(Model::new)
            .map_err(|e| raise(py, &e))
    }

    fn set_cells(
        &mut self,
        py: Python<'_>,
        centres: PyReadonlyArray1<'_, f64>,
        volumes: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<()> {
        let (c, v) = (values(&centres, "centres")?, values(&volumes, "volumes")?);
        self.run(py, |m| m.set_cells(c, v))
    }

    fn set_cell_boxes(
        &mut self,
        py: Python<'_>,
        lower: PyReadonlyArray1<'_, f64>,
        upper: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<()> {
        let (a, b) = (values(&lower, "lower")?, values(&upper, "upper")?);
        self.run(py, |m| m.set_cell_boxes(a, b))
    }

    fn set_cell_polyhedra(
        &mut self,
        py: Python<'_>,
        cell_faces: PyReadonlyArray1<'_, u64>,
        face_nodes: PyReadonlyArray1<'_, u64>,
        nodes: PyReadonlyArray1<'_, u64>,
        vertices: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<()> {
        let (cf, fnodes, n) = (
            indices(&cell_faces, "cell_faces")?,
            indices(&face_nodes, "face_nodes")?,
            indices(&nodes, "nodes")?,
        );
        let x = values(&vertices, "vertices")?;
        self.run(py, |m| m.set_cell_polyhedra(&cf, &fnodes, &n, x))
    }

    /// The host's sum across ranks: `sum(buffer)` adds a float64 array in place over the
    /// ranks (mpi4py: `comm.Allreduce(MPI.IN_PLACE, buffer)`); None: serial.
    #[pyo3(signature = (sum))]
    fn set_allreduce(&mut self, sum: Option<Py<PyAny>>) {
        let slot = self.reduction_error.clone();
        let reducer = sum.map(|sum| {
            Box::new(move |buffer: &mut [f64]| {
                Python::attach(|py| {
                    let array = PyArray1::from_slice(py, buffer);
                    let summed = sum.call1(py, (array.clone(),)).and_then(|_| {
                        let values = array.readonly();
                        buffer.copy_from_slice(values.as_slice()?);
                        Ok(())
                    });
                    summed.map_err(|e| {
                        let why = e.to_string();
                        if let Ok(mut first) = slot.lock() {
                            first.get_or_insert(e);
                        }
                        why
                    })
                })
            }) as vbm::model::Reducer
        });
        self.inner.set_reducer(reducer);
    }

    fn set_halo_cells(&mut self, py: Python<'_>, count: usize) -> PyResult<()> {
        self.run(py, |m| m.set_halo_cells(count))
    }

    fn set_rotor_pose(
        &mut self,
        py: Python<'_>,
        index: usize,
        centre: [f64; 3],
        pitch_deg: f64,
        bank_deg: f64,
    ) -> PyResult<()> {
        self.run(py, |m| {
            m.set_rotor_pose(index, centre, pitch_deg.to_radians(), bank_deg.to_radians())
        })
    }

    fn set_rotor_cells(
        &mut self,
        py: Python<'_>,
        index: usize,
        cells: PyReadonlyArray1<'_, u64>,
        areas: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<()> {
        let (c, a) = (indices(&cells, "cells")?, values(&areas, "areas")?);
        self.run(py, |m| m.set_rotor_cells(index, &c, a))
    }

    fn set_rotor_pitch(
        &mut self,
        py: Python<'_>,
        index: usize,
        collective_deg: f64,
        cyclic_cos_deg: f64,
        cyclic_sin_deg: f64,
    ) -> PyResult<()> {
        let pitch = Pitch {
            collective: collective_deg.to_radians(),
            cyclic_cos: cyclic_cos_deg.to_radians(),
            cyclic_sin: cyclic_sin_deg.to_radians(),
        };
        self.run(py, |m| m.set_rotor_pitch(index, pitch))
    }

    fn set_rotor_speed(&mut self, py: Python<'_>, index: usize, rpm: f64) -> PyResult<()> {
        self.run(py, |m| m.set_rotor_speed(index, rpm))
    }

    fn set_rotor_drive_torque(
        &mut self,
        py: Python<'_>,
        index: usize,
        torque: f64,
    ) -> PyResult<()> {
        self.run(py, |m| m.set_rotor_drive_torque(index, torque))
    }

    fn update_rotor(&mut self, py: Python<'_>, index: usize, json: &str) -> PyResult<()> {
        self.run(py, |m| m.update_rotor(index, json))
    }

    fn set_rotor_flapping(
        &mut self,
        py: Python<'_>,
        index: usize,
        coning_deg: f64,
        cos_deg: f64,
        sin_deg: f64,
    ) -> PyResult<()> {
        let flapping = Flapping {
            coning: coning_deg.to_radians(),
            cos: cos_deg.to_radians(),
            sin: sin_deg.to_radians(),
        };
        self.run(py, |m| m.set_rotor_flapping(index, flapping))
    }

    fn set_rotor_advance_speed(
        &mut self,
        py: Python<'_>,
        index: usize,
        speed: Option<f64>,
    ) -> PyResult<()> {
        self.run(py, |m| m.set_rotor_advance_speed(index, speed))
    }

    fn set_rotor_rates(&mut self, py: Python<'_>, index: usize, omega: [f64; 3]) -> PyResult<()> {
        self.run(py, |m| m.set_rotor_rates(index, omega))
    }

    fn set_rotor_acceleration(
        &mut self,
        py: Python<'_>,
        index: usize,
        acceleration: [f64; 3],
    ) -> PyResult<()> {
        self.run(py, |m| m.set_rotor_acceleration(index, acceleration))
    }

    fn advance(&mut self, py: Python<'_>, dt: f64) -> PyResult<()> {
        self.run(py, |m| m.advance(dt))
    }

    fn time(&self) -> f64 {
        self.inner.time()
    }

    fn save_state(&self) -> String {
        self.inner.save_state()
    }

    fn restore_state(&mut self, py: Python<'_>, state: String) -> PyResult<()> {
        self.run(py, |m| m.restore_state(&state))
    }

    /// The sources [N/m³] (3n flat) and, if asked for, the implicit coefficients (n).
    #[pyo3(signature = (velocity, density, implicit))]
    fn compute_sources<'py>(
        &mut self,
        py: Python<'py>,
        velocity: PyReadonlyArray1<'py, f64>,
        density: Option<PyReadonlyArray1<'py, f64>>,
        implicit: bool,
    ) -> PyResult<Sources<'py>> {
        let n = self.inner.cell_count();
        self.sources(py, n, (velocity, density), implicit, |m, u, d, s, i| {
            m.compute_sources(u, d, s, i)
        })
    }

    /// As `compute_sources` with one entry per disk cell, in the order of `disk_cells`.
    #[pyo3(signature = (velocity, density, implicit))]
    fn compute_sources_sparse<'py>(
        &mut self,
        py: Python<'py>,
        velocity: PyReadonlyArray1<'py, f64>,
        density: Option<PyReadonlyArray1<'py, f64>>,
        implicit: bool,
    ) -> PyResult<Sources<'py>> {
        let cells = self.inner.disk_cells().to_vec();
        self.sources(
            py,
            cells.len(),
            (velocity, density),
            implicit,
            |m, u, d, s, i| m.compute_sources_sparse(&cells, u, d, s, i),
        )
    }

    fn disk_cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        let cells: Vec<u64> = self.inner.disk_cells().iter().map(|&c| c as u64).collect();
        PyArray1::from_vec(py, cells)
    }

    fn disk_cell_count(&self) -> usize {
        self.inner.disk_cells().len()
    }

    fn cell_count(&self) -> usize {
        self.inner.cell_count()
    }

    fn rotor_names(&self) -> Vec<String> {
        self.inner
            .rotors()
            .iter()
            .map(|r| r.name().to_string())
            .collect()
    }

    /// Rotor `index`'s state as JSON text (the Python layer makes a dataclass of it).
    fn rotor_state(&self, py: Python<'_>, index: usize) -> PyResult<String> {
        let s = self.rotor(py, ("rotor_state", index), |m| m.rotor_state(index))?;
        let deg = |r: f64| r.to_degrees();
        let state = serde_json::json!({
            "name": s.name,
            "loads": s.loads,
            "pitch_deg": [deg(s.pitch.collective), deg(s.pitch.cyclic_cos), deg(s.pitch.cyclic_sin)],
            "flapping_deg": s.flapping.to_array().map(deg),
            "flap_rates_deg_s": s.rates.flap.map(deg),
            "hub_rates": [s.rates.hub.x, s.rates.hub.y, s.rates.hub.z],
            "rpm": s.speed * 60.0 / std::f64::consts::TAU,
            "shaft_torque": s.shaft_torque,
            "clamp_counts": {
                "lookups": s.clamp_counts.lookups,
                "alpha": s.clamp_counts.alpha,
                "mach": s.clamp_counts.mach,
                "reynolds": s.clamp_counts.reynolds,
            },
            "trim_residual": s.trim_residual,
            "trim_iterations": s.trim_iterations,
            "trim_status": s.trim_status,
        });
        Ok(state.to_string())
    }

    /// Rotor `index`'s disk-loading records: the field names and one row per disk cell.
    fn records<'py>(
        &self,
        py: Python<'py>,
        index: usize,
    ) -> PyResult<(Vec<&'static str>, Bound<'py, PyArray2<f64>>)> {
        let records = self.rotor(py, ("records", index), |m| m.records(index))?;
        let columns = &vbm::physics::DISK_RECORD_COLUMNS;
        let rows: Vec<Vec<f64>> = records
            .iter()
            .map(|r| columns.iter().map(|c| (c.value)(r)).collect())
            .collect();
        let names: Vec<&'static str> = columns.iter().map(|c| c.name).collect();
        Ok((names.clone(), table(py, &rows, names.len())?))
    }

    /// Rotor `index`'s trim history: the field names and one row per update.
    fn trim_history<'py>(
        &self,
        py: Python<'py>,
        index: usize,
    ) -> PyResult<(Vec<&'static str>, Bound<'py, PyArray2<f64>>)> {
        let history = self.rotor(py, ("trim_history", index), |m| m.trim_history(index))?;
        let rows: Vec<Vec<f64>> = history
            .iter()
            .map(|t| {
                vec![
                    t.iteration as f64,
                    t.collective_deg,
                    t.cyclic_cos_deg,
                    t.cyclic_sin_deg,
                    t.ct,
                    t.cmx,
                    t.cmy,
                    t.coning_deg,
                    t.flap_cos_deg,
                    t.flap_sin_deg,
                    t.rpm,
                    t.residual,
                    t.flap_residual,
                ]
            })
            .collect();
        let names = vec![
            "iteration",
            "collective_deg",
            "cyclic_cos_deg",
            "cyclic_sin_deg",
            "ct",
            "cmx",
            "cmy",
            "coning_deg",
            "flap_cos_deg",
            "flap_sin_deg",
            "rpm",
            "residual",
            "flap_residual",
        ];
        Ok((names.clone(), table(py, &rows, names.len())?))
    }

    /// The force on the blades [N] of each of rotor `index`'s disk cells, (m, 3).
    fn cell_forces<'py>(
        &self,
        py: Python<'py>,
        index: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let forces = self.rotor(py, ("cell_forces", index), |m| m.cell_forces(index))?;
        let rows: Vec<Vec<f64>> = forces.iter().map(|f| vec![f.x, f.y, f.z]).collect();
        table(py, &rows, 3)
    }

    /// Actuator line `index`'s element positions (n, 3) [m] and each blade's root thrust,
    /// flap and lag moments (blades, 3); an error for a disk.
    #[allow(clippy::type_complexity)]
    fn line_elements<'py>(
        &self,
        py: Python<'py>,
        index: usize,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let call = ("line_elements", index);
        let Some((at, loads)) = self.rotor(py, call, |m| Some(m.line_elements(index)))? else {
            let why = format!(
                "line_elements: rotor {index} is a disk; only an actuator line (\"actuator\": \"line\") has elements"
            );
            return Err(raise(py, &vbm::Error::input(why)));
        };
        let positions: Vec<Vec<f64>> = at.iter().map(|x| vec![x.x, x.y, x.z]).collect();
        let blades: Vec<Vec<f64>> = loads
            .iter()
            .map(|b| vec![b.thrust, b.flap_moment, b.lag_moment])
            .collect();
        Ok((table(py, &positions, 3)?, table(py, &blades, 3)?))
    }

    fn warnings(&self) -> Vec<String> {
        self.inner
            .warnings()
            .iter()
            .map(|w| w.to_string())
            .collect()
    }

    fn write_disk_loading_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let m = &self.inner;
        let rows = m.rotors().iter().enumerate().flat_map(|(i, rotor)| {
            m.records(i)
                .unwrap_or_default()
                .iter()
                .map(move |r| (rotor.name(), r))
        });
        vbm::model::output::write_disk_loading_csv(&path, rows).map_err(|e| raise(py, &e))
    }
}

impl Model {
    /// Rotor `index`'s part `f`, or the model's range error of `call`.
    fn rotor<'a, T>(
        &'a self,
        py: Python<'_>,
        (call, index): (&'static str, usize),
        f: impl FnOnce(&'a RustModel) -> Option<T>,
    ) -> PyResult<T> {
        self.inner
            .check_rotor(call, index)
            .map_err(|e| raise(py, &e))?;
        Ok(f(&self.inner).expect("the rotor exists"))
    }

    /// Evaluates into new arrays of `n` entries with the GIL released.
    fn sources<'py>(
        &mut self,
        py: Python<'py>,
        n: usize,
        (velocity, density): (
            PyReadonlyArray1<'py, f64>,
            Option<PyReadonlyArray1<'py, f64>>,
        ),
        implicit: bool,
        compute: impl FnOnce(
                &mut RustModel,
                &[f64],
                Option<&[f64]>,
                &mut [f64],
                Option<&mut [f64]>,
            ) -> vbm::Result<()>
            + Send,
    ) -> PyResult<Sources<'py>> {
        let u = values(&velocity, "velocity")?;
        let d = density.as_ref().map(|d| values(d, "density")).transpose()?;
        let mut source = vec![0.0; 3 * n];
        let mut coefficients = implicit.then(|| vec![0.0; n]);
        self.run(py, |m| {
            compute(m, u, d, &mut source, coefficients.as_deref_mut())
        })?;
        Ok((
            PyArray1::from_vec(py, source),
            coefficients.map(|c| PyArray1::from_vec(py, c)),
        ))
    }
}

/// Rows of `width` values as a 2-D array.
fn table<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    width: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if rows.is_empty() {
        let empty = numpy::ndarray::Array2::<f64>::zeros((0, width));
        return Ok(PyArray2::from_owned_array(py, empty));
    }
    PyArray2::from_vec2(py, rows).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// An airfoil table (`vbm::airfoil::Airfoil`).
#[pyclass(module = "vbm._vbm")]
struct Airfoil {
    inner: vbm::airfoil::Airfoil,
}

#[pymethods]
impl Airfoil {
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| vbm::airfoil::format::load(&path, None))
            .map(|inner| Airfoil { inner })
            .map_err(|e| raise(py, &e))
    }

    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    fn min_cd(&self) -> f64 {
        self.inner.min_cd()
    }

    /// Cl, Cd and Cm (NaN without a Cm table) at each (α [deg], Re, Mach) of the flat arrays.
    #[allow(clippy::type_complexity)]
    fn lookup<'py>(
        &self,
        py: Python<'py>,
        alpha_deg: PyReadonlyArray1<'py, f64>,
        reynolds: PyReadonlyArray1<'py, f64>,
        mach: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let (a, re, m) = (
            values(&alpha_deg, "alpha_deg")?,
            values(&reynolds, "reynolds")?,
            values(&mach, "mach")?,
        );
        let table = &self.inner;
        let has_cm = table.cm().is_some();
        let (cl, cd, cm) = py.detach(|| {
            let (mut cl, mut cd, mut cm) = (
                Vec::with_capacity(a.len()),
                Vec::with_capacity(a.len()),
                Vec::with_capacity(a.len()),
            );
            for k in 0..a.len() {
                let c = table.lookup_deg(a[k], re[k], m[k]);
                cl.push(c.cl);
                cd.push(c.cd);
                cm.push(if has_cm {
                    table.cm_deg(a[k], re[k], m[k]).0
                } else {
                    f64::NAN
                });
            }
            (cl, cd, cm)
        });
        Ok((
            PyArray1::from_vec(py, cl),
            PyArray1::from_vec(py, cd),
            PyArray1::from_vec(py, cm),
        ))
    }
}

/// Runs a case (`vbm run`): a file, or JSON text with the folder its relative paths resolve
/// against. Returns the summary as JSON text and the output folder.
#[pyfunction]
#[pyo3(signature = (path, text, base_dir, output, progress))]
fn run_case(
    py: Python<'_>,
    path: Option<PathBuf>,
    text: Option<String>,
    base_dir: PathBuf,
    output: Option<PathBuf>,
    progress: bool,
) -> PyResult<(String, String)> {
    let result = py.detach(|| -> vbm_case::Result<(String, PathBuf)> {
        let case = match (&path, &text) {
            (Some(path), _) => vbm_case::Case::from_file(path)?,
            (None, Some(text)) => vbm_case::Case::parse(
                text,
                Source {
                    origin: "<dict>".into(),
                    base_dir: base_dir.clone(),
                },
            )?,
            (None, None) => {
                return Err(vbm_case::Error::Case(
                    "run: give a case file or a case".into(),
                ))
            }
        };
        let dir = vbm_case::output_dir(&case, output.as_deref());
        let report = vbm_case::Report {
            plotter: None,
            progress: progress.then_some(&Stderr as &dyn vbm_case::Progress),
            interrupt: None,
        };
        let summary = vbm_case::run_case(&case, &dir, &report)?;
        let json =
            serde_json::to_string(&summary).map_err(|e| vbm_case::Error::Case(e.to_string()))?;
        Ok((json, dir))
    });
    let (summary, dir) = result.map_err(|e| raise_run(py, &e))?;
    Ok((summary, display(&dir)))
}

/// A run's progress as lines on standard error: the start, every tenth of the iterations and
/// the notes.
struct Stderr;

/// The iterations of the run in progress, for the tenths.
static TOTAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

impl vbm_case::Progress for Stderr {
    fn start(&self, total: u64) {
        TOTAL.store(total, std::sync::atomic::Ordering::Relaxed);
        eprintln!("vbm: up to {total} iterations");
    }

    fn update(&self, position: u64, message: &str) {
        let tenth = (TOTAL.load(std::sync::atomic::Ordering::Relaxed) / 10).max(1);
        if position % tenth == 0 {
            eprintln!("vbm: iteration {position}: {message}");
        }
    }

    fn note(&self, message: &str) {
        eprintln!("vbm: {message}");
    }

    fn finish(&self) {}
}

/// Every vbm error kind with its C status, its name in `vbm.h`, the `vbm.errors` class and the
/// `vbm` program's exit code (the one list they all come from).
#[pyfunction]
fn error_kinds() -> Vec<(String, i32, &'static str, &'static str, u8)> {
    vbm::ErrorKind::ALL
        .iter()
        .map(|k| {
            let kind = format!("{:?}", k.kind).to_lowercase();
            (kind, k.status, k.status_name, k.exception, k.exit_code)
        })
        .collect()
}

fn display(path: &Path) -> String {
    path.display().to_string()
}

/// The vbm library's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _vbm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Airfoil>()?;
    m.add_function(wrap_pyfunction!(run_case, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(error_kinds, m)?)?;
    Ok(())
}
