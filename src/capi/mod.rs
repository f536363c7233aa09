//! The C ABI (`docs/integration/c-api.md`). The only module with `unsafe` code: each exported function checks its
//! arguments, turns pointers into slices, calls one method of [`Model`], and maps the result to
//! a status code. One guard runs every body under `catch_unwind`, so no panic crosses the
//! boundary; the detailed message of the last failure is kept per thread.
//!
//! Rules for every function: a NULL pointer with a length of 0 is valid (a rank without disk
//! cells is normal); outputs are written only on success; `vbm_model_destroy(NULL)` is a no-op.
#![allow(unsafe_code)]
#![allow(non_camel_case_types)]
// Units in brackets ("[m]", "[deg]") are for the C header the comments become, not links.
#![allow(rustdoc::broken_intra_doc_links)]

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use crate::model::output;
use crate::model::Model;
use crate::physics::{DiskRecord, RecordColumn, TrimStatus, DISK_RECORD_COLUMNS};
use crate::rotor::Pitch;
use crate::util::error::{Error, ErrorKind};

/// Success.
pub const VBM_OK: c_int = 0;
/// A required pointer was NULL.
pub const VBM_ERR_NULL: c_int = 1;
/// An array length does not fit (e.g. n differs from the n given to set_cells).
pub const VBM_ERR_SIZE: c_int = 2;
/// A value is invalid (NaN velocity, negative volume, ...).
pub const VBM_ERR_INPUT: c_int = 3;
/// The configuration has problems (unknown key, missing key, value out of range, ...).
pub const VBM_ERR_CONFIG: c_int = 4;
/// A file could not be read or written.
pub const VBM_ERR_IO: c_int = 5;
/// A file could not be parsed (airfoil table: file and line in the message).
pub const VBM_ERR_PARSE: c_int = 6;
/// A call was made out of order (e.g. compute before set_cells).
pub const VBM_ERR_ORDER: c_int = 7;
/// An index is out of range (e.g. a rotor that does not exist).
pub const VBM_ERR_RANGE: c_int = 8;
/// A string is not valid UTF-8.
pub const VBM_ERR_UTF8: c_int = 9;
/// An internal error (a bug in vbm, caught before it crossed the boundary).
pub const VBM_ERR_PANIC: c_int = 10;
/// An iteration diverged or found no solution (the flap equations over a time step). Since 0.4.
pub const VBM_ERR_DIVERGED: c_int = 11;
/// The system refused a resource (worker threads, memory). Since 0.4.
pub const VBM_ERR_SYSTEM: c_int = 12;

/// An opaque model: rotors, the host's cells and their evaluation.
pub struct vbm_model {
    model: Model,
}

/// Sums `n` doubles of `buf` in place across the ranks of a parallel host (e.g. with
/// `MPI_Allreduce(MPI_IN_PLACE, buf, n, MPI_DOUBLE, MPI_SUM, comm)`); `ctx` is passed through.
pub type vbm_allreduce_fn = Option<unsafe extern "C" fn(buf: *mut f64, n: usize, ctx: *mut c_void)>;

/// `vbm_allreduce_fn` that reports failure: returns 0 when the sum is done, else the host's
/// error code (e.g. what `MPI_Allreduce` returned), which fails the vbm call in progress with
/// VBM_ERR_SYSTEM and leaves the model as it was before the call. Since 0.4.
pub type vbm_allreduce_checked_fn =
    Option<unsafe extern "C" fn(buf: *mut f64, n: usize, ctx: *mut c_void) -> c_int>;

/// The state of one rotor after the last `vbm_model_compute_sources` (SI units, angles in
/// degrees, coefficients as in docs/theory/frames.md).
///
/// Growth policy: fields are only ever appended (never removed, reordered or retyped), each
/// 8 bytes, so the struct of an older header is a prefix of a newer one; read it with
/// `vbm_model_rotor_state_sized(m, i, &s, sizeof s)`, which writes nothing past `sizeof s`.
/// Appending fields or functions raises VBM_VERSION_MINOR; removing or changing any raises
/// VBM_VERSION_MAJOR and the soname of the shared library (`libvbm.so.<major>`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct vbm_rotor_state {
    /// Thrust along the disk normal [N].
    pub thrust: f64,
    /// Shaft torque (positive: the shaft must supply it) [N·m].
    pub torque: f64,
    /// Power [W].
    pub power: f64,
    /// Hub moment about x' [N·m].
    pub mx: f64,
    /// Hub moment about y' [N·m].
    pub my: f64,
    /// Thrust coefficient T/(ρπR²(ΩR)²).
    pub ct: f64,
    /// Torque coefficient Q/(ρπR²(ΩR)²R).
    pub cq: f64,
    /// Power coefficient P/(ρπR²(ΩR)³) (equal to CQ).
    pub cp: f64,
    /// Hub moment coefficient about x', Mx/(ρπR²(ΩR)²R).
    pub cmx: f64,
    /// Hub moment coefficient about y', My/(ρπR²(ΩR)²R).
    pub cmy: f64,
    /// Collective pitch θ0 [deg].
    pub collective_deg: f64,
    /// Cosine cyclic θ1c [deg].
    pub cyclic_cos_deg: f64,
    /// Sine cyclic θ1s [deg].
    pub cyclic_sin_deg: f64,
    /// L2 norm of the trim's coefficient error at its latest update.
    pub trim_residual: f64,
    /// Trim updates made.
    pub trim_iterations: u64,
    /// Disk cells on this rank.
    pub disk_cells_local: u64,
    /// Disk cells on all ranks.
    pub disk_cells_global: u64,
    /// Σ ΔS over all ranks [m²].
    pub disk_area: f64,
    /// Disk centre (hub) [m].
    pub centre: [f64; 3],
    /// Unit disk normal n (the thrust direction; the implicit coefficient is ∂(S·n)/∂(u·n)).
    pub normal: [f64; 3],
    // Since vbm 0.2 (blade motion, docs/theory/flapping.md):
    /// Coning β0 [deg] (prescribed, or the flap equation's solution).
    pub beta0_deg: f64,
    /// Longitudinal flapping β1c [deg] (blade up at ψ = 0 for β1c > 0).
    pub beta1c_deg: f64,
    /// Lateral flapping β1s [deg].
    pub beta1s_deg: f64,
    /// In-plane hub force H along −x' [N].
    pub h_force: f64,
    /// In-plane hub force Y along y' [N].
    pub y_force: f64,
    /// Since 0.3: mean speed of the air through the disk against the normal,
    /// Σ ΔS (−u·n) / Σ ΔS over the velocities passed (flight speed + induced velocity) [m/s].
    pub inflow: f64,
    // Since 0.4 (blade dynamics, docs/theory/flapping.md):
    /// Coning rate β̇0 [deg/s] (time-accurate runs; 0 when steady).
    pub beta0_rate_deg_s: f64,
    /// Longitudinal flapping rate β̇1c [deg/s].
    pub beta1c_rate_deg_s: f64,
    /// Lateral flapping rate β̇1s [deg/s].
    pub beta1s_rate_deg_s: f64,
    /// Status of the latest trim update: VBM_TRIM_IDLE, _CONVERGING, _CONVERGED, _DAMPED,
    /// _LIMITED or _FAILED.
    pub trim_status: u64,
    /// L2 norm of the flap equation's residuals at the last evaluation, in units of
    /// ρπR²(ΩR)²R/N_b (0 for prescribed flapping; near 0 once a steady solution is found).
    pub flap_residual: f64,
    /// The aerodynamic moment about x' (Σ r × F of the applied forces) [N·m]; `mx` is what
    /// the hub transmits.
    pub aero_mx: f64,
    /// The aerodynamic moment about y' [N·m].
    pub aero_my: f64,
    /// The force along n the hub receives [N]: the thrust less the blades' inertial force of
    /// coning in time, plus their apparent weight.
    pub hub_thrust: f64,
    // Since 0.4 (run-time control, docs/integration/run-time-control.md):
    /// Rotor speed [rev/min] (the configured one unless the host or an rpm trim moved it).
    pub rpm: f64,
    /// A turbine's tip-speed ratio ΩR/V on its wind V (the advance speed); 0 for a rotor not
    /// marked `"turbine": true` or without a wind.
    pub tip_speed_ratio: f64,
    /// A turbine's power coefficient −P/(½ρπR²V³) (positive when it extracts power); else 0.
    pub cp_wind: f64,
    /// A turbine's thrust coefficient −T/(½ρπR²V²) (positive along the flow); else 0.
    pub ct_wind: f64,
    /// The shaft torque the rotor's drive took over the last time step (positive: taken from
    /// the rotor, as a generator's) [N·m]; 0 without a drive (docs/theory/drive.md).
    pub shaft_torque: f64,
}

/// `vbm_rotor_state.trim_status`: no update yet, or no trim.
pub const VBM_TRIM_IDLE: u64 = 0;
/// A Newton step was taken; the residual is above the tolerance.
pub const VBM_TRIM_CONVERGING: u64 = 1;
/// The residual is below the tolerance.
pub const VBM_TRIM_CONVERGED: u64 = 2;
/// The Jacobian was singular or ill-conditioned: a damped step was taken.
pub const VBM_TRIM_DAMPED: u64 = 3;
/// The step or the angles hit their limits.
pub const VBM_TRIM_LIMITED: u64 = 4;
/// The coefficients were not finite: the angles were kept.
pub const VBM_TRIM_FAILED: u64 = 5;

/// The C code of a trim status.
fn trim_status_code(status: TrimStatus) -> u64 {
    match status {
        TrimStatus::Idle => VBM_TRIM_IDLE,
        TrimStatus::Converging => VBM_TRIM_CONVERGING,
        TrimStatus::Converged => VBM_TRIM_CONVERGED,
        TrimStatus::Damped => VBM_TRIM_DAMPED,
        TrimStatus::Limited => VBM_TRIM_LIMITED,
        TrimStatus::Failed => VBM_TRIM_FAILED,
    }
}

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

fn set_error(message: String) {
    LAST_ERROR.with(|e| *e.borrow_mut() = message);
}

/// The C status codes are [`ErrorKind`]'s, checked here at compile time (cbindgen needs the
/// literals above).
const _: () = {
    let statuses = [
        (VBM_ERR_NULL, ErrorKind::Null),
        (VBM_ERR_SIZE, ErrorKind::Size),
        (VBM_ERR_INPUT, ErrorKind::Input),
        (VBM_ERR_CONFIG, ErrorKind::Config),
        (VBM_ERR_IO, ErrorKind::Io),
        (VBM_ERR_PARSE, ErrorKind::Parse),
        (VBM_ERR_ORDER, ErrorKind::Order),
        (VBM_ERR_RANGE, ErrorKind::Range),
        (VBM_ERR_UTF8, ErrorKind::Utf8),
        (VBM_ERR_PANIC, ErrorKind::Internal),
        (VBM_ERR_DIVERGED, ErrorKind::Diverged),
        (VBM_ERR_SYSTEM, ErrorKind::System),
    ];
    let mut i = 0;
    while i < statuses.len() {
        assert!(statuses[i].0 == statuses[i].1.status());
        i += 1;
    }
};

/// A failure of an exported function: the library's error, or the C layer's own (a NULL
/// pointer, a string that is not UTF-8).
type Failure = Error;

/// Runs `body` so that no panic escapes, records the message of a failure, and returns the
/// status code. Every exported function goes through here.
fn guard(function: &'static str, body: impl FnOnce() -> Result<(), Failure>) -> c_int {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => VBM_OK,
        Ok(Err(error)) => {
            let status = error.kind().status();
            // A call's error names the C function that failed; others get it in front.
            set_error(match error {
                Error::Call(_) => error.in_call(function).to_string(),
                other => format!("{function}: {other}"),
            });
            status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            set_error(format!(
                "{function}: internal error (please report it): {what}"
            ));
            VBM_ERR_PANIC
        }
    }
}

fn null(what: &str) -> Failure {
    Error::new(ErrorKind::Null, format!("{what} is NULL"))
}

/// A slice of `len` values at `ptr`; NULL is accepted only when `len` is 0.
///
/// # Safety
/// `ptr` must point to `len` valid values (or be NULL with `len` 0).
unsafe fn slice<'a, T>(ptr: *const T, len: usize, what: &str) -> Result<&'a [T], Failure> {
    if len == 0 {
        return Ok(&[]);
    }
    fits_in_memory::<T>(len, what)?;
    if ptr.is_null() {
        return Err(Error::new(
            ErrorKind::Null,
            format!("{what} is NULL but {len} values were announced"),
        ));
    }
    Ok(std::slice::from_raw_parts(ptr, len))
}

/// `len` values of `T` fit in one allocation (at most isize::MAX bytes), as a slice needs.
fn fits_in_memory<T>(len: usize, what: &str) -> Result<(), Failure> {
    if len <= isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        Ok(())
    } else {
        Err(Error::new(
            ErrorKind::Size,
            format!("{what}: {len} values cannot exist in memory; check the count passed"),
        ))
    }
}

/// `per` × `n` values of `what` (3 per cell for vectors), or a size error where the product
/// overflows.
fn values_for(n: usize, per: usize, what: &str) -> Result<usize, Failure> {
    n.checked_mul(per).ok_or_else(|| {
        Error::new(
            ErrorKind::Size,
            format!(
                "{what}: {per} × {n} values overflow the address space; check the count passed"
            ),
        )
    })
}

/// A mutable slice of `len` values at `ptr`; NULL is accepted only when `len` is 0.
///
/// # Safety
/// `ptr` must point to `len` writable values (or be NULL with `len` 0).
unsafe fn slice_mut<'a, T>(ptr: *mut T, len: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if len == 0 {
        return Ok(&mut []);
    }
    fits_in_memory::<T>(len, what)?;
    if ptr.is_null() {
        return Err(Error::new(
            ErrorKind::Null,
            format!("{what} is NULL but {len} values were announced"),
        ));
    }
    Ok(std::slice::from_raw_parts_mut(ptr, len))
}

/// A UTF-8 string from a NUL-terminated C string.
///
/// # Safety
/// `ptr` must be NULL or a valid NUL-terminated string.
unsafe fn string<'a>(ptr: *const c_char, what: &str) -> Result<&'a str, Failure> {
    if ptr.is_null() {
        return Err(null(what));
    }
    CStr::from_ptr(ptr)
        .to_str()
        .map_err(|e| Error::new(ErrorKind::Utf8, format!("{what} is not valid UTF-8: {e}")))
}

/// # Safety
/// `m` must be NULL or a handle from `vbm_model_create_*` not yet destroyed.
unsafe fn model<'a>(m: *const vbm_model) -> Result<&'a Model, Failure> {
    m.as_ref()
        .map(|h| &h.model)
        .ok_or_else(|| null("the model handle"))
}

/// # Safety
/// As [`model`], and no other reference to the handle may be live.
unsafe fn model_mut<'a>(m: *mut vbm_model) -> Result<&'a mut Model, Failure> {
    m.as_mut()
        .map(|h| &mut h.model)
        .ok_or_else(|| null("the model handle"))
}

fn rotor_index(model: &Model, rotor: usize) -> Result<usize, Failure> {
    // The guard puts the C function's name on the error.
    model.check_rotor("vbm", rotor).map(|()| rotor)
}

/// Stores a new handle for `model` in `*out` (checked non-NULL by the caller).
fn boxed(model: Model, out: *mut *mut vbm_model) {
    // SAFETY: the caller checked `out` for NULL.
    unsafe { *out = Box::into_raw(Box::new(vbm_model { model })) };
}

/// Creates a model from a JSON configuration file; relative airfoil paths resolve against the
/// file's folder. The handle uses the configuration's `threads` (default 1).
///
/// Writes the new handle to `*out` on success. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_UTF8,
/// VBM_ERR_IO (file or airfoil missing), VBM_ERR_CONFIG, VBM_ERR_PARSE.
///
/// # Safety
/// `json_path` must be a NUL-terminated string; `out` must point to writable storage.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_create_from_file(
    json_path: *const c_char,
    out: *mut *mut vbm_model,
) -> c_int {
    guard("vbm_model_create_from_file", || {
        if out.is_null() {
            return Err(null("out"));
        }
        let path = string(json_path, "json_path")?;
        let (config, source) = crate::config::Config::from_file(Path::new(path))?;
        let threads = Some(config.threads.unwrap_or(1));
        boxed(Model::from_config(&config, &source, threads)?, out);
        Ok(())
    })
}

/// Creates a model from JSON text; relative airfoil paths resolve against `base_dir` (NULL:
/// the current folder). Otherwise as `vbm_model_create_from_file`.
///
/// # Safety
/// `json` (and `base_dir` if not NULL) must be NUL-terminated strings; `out` writable.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_create_from_string(
    json: *const c_char,
    base_dir: *const c_char,
    out: *mut *mut vbm_model,
) -> c_int {
    guard("vbm_model_create_from_string", || {
        if out.is_null() {
            return Err(null("out"));
        }
        let text = string(json, "json")?;
        let base = if base_dir.is_null() {
            "."
        } else {
            string(base_dir, "base_dir")?
        };
        let config = crate::config::Config::parse(text, "<string>")?;
        let source = crate::config::Source {
            origin: "<string>".into(),
            base_dir: Path::new(base).to_path_buf(),
        };
        let threads = Some(config.threads.unwrap_or(1));
        boxed(Model::from_config(&config, &source, threads)?, out);
        Ok(())
    })
}

/// Destroys a model. NULL is a no-op.
///
/// # Safety
/// `m` must be NULL or a handle from `vbm_model_create_*`, destroyed only once.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_destroy(m: *mut vbm_model) {
    if !m.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(m))));
    }
}

/// Registers the host's `n` cells: `centres` holds 3n interleaved coordinates [m], `volumes`
/// n volumes [m³] (> 0). Locates every rotor's disk cells (floating disks once their geometry
/// is set). Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_INPUT (the message names the cell),
/// VBM_ERR_RANGE (a listed cell beyond n).
///
/// # Safety
/// `centres` and `volumes` must hold 3n and n doubles (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_cells(
    m: *mut vbm_model,
    n: usize,
    centres: *const f64,
    volumes: *const f64,
) -> c_int {
    guard("vbm_model_set_cells", || {
        let model = model_mut(m)?;
        let centres = slice(centres, values_for(n, 3, "centres")?, "centres")?;
        let volumes = slice(volumes, n, "volumes")?;
        model.set_cells(centres, volumes)?;
        Ok(())
    })
}

/// Registers the cells' geometry as axis-aligned boxes, for floating disks: `box_min` and
/// `box_max` hold 3n interleaved corners [m]; n must equal the n of `vbm_model_set_cells`.
/// Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_SIZE, VBM_ERR_INPUT (disk outside the mesh, or
/// partly outside with "coverage": "error").
///
/// # Safety
/// `box_min` and `box_max` must hold 3n doubles (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_cell_boxes(
    m: *mut vbm_model,
    n: usize,
    box_min: *const f64,
    box_max: *const f64,
) -> c_int {
    guard("vbm_model_set_cell_boxes", || {
        let model = model_mut(m)?;
        check_n(model, n)?;
        model.set_cell_boxes(
            slice(box_min, values_for(n, 3, "box_min")?, "box_min")?,
            slice(box_max, values_for(n, 3, "box_max")?, "box_max")?,
        )?;
        Ok(())
    })
}

/// Registers the cells' geometry as convex polyhedra in CSR form, for floating disks: cell i
/// has the faces `cell_faces[i] .. cell_faces[i+1]` (n + 1 offsets), face f the vertex loop
/// `nodes[face_nodes[f] .. face_nodes[f+1]]` (n_faces + 1 offsets into `nodes`, n_nodes
/// entries), each an index into `vertices` (3 doubles per vertex, n_vertices vertices [m]).
/// Loops may run either way. Returns as `vbm_model_set_cell_boxes`.
///
/// # Safety
/// Every array must hold the stated number of values.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_cell_polyhedra(
    m: *mut vbm_model,
    n: usize,
    cell_faces: *const usize,
    n_faces: usize,
    face_nodes: *const usize,
    n_nodes: usize,
    nodes: *const usize,
    n_vertices: usize,
    vertices: *const f64,
) -> c_int {
    guard("vbm_model_set_cell_polyhedra", || {
        let model = model_mut(m)?;
        check_n(model, n)?;
        model.set_cell_polyhedra(
            slice(cell_faces, n + 1, "cell_faces")?,
            slice(face_nodes, n_faces + 1, "face_nodes")?,
            slice(nodes, n_nodes, "nodes")?,
            slice(vertices, values_for(n_vertices, 3, "vertices")?, "vertices")?,
        )?;
        Ok(())
    })
}

fn check_n(model: &Model, n: usize) -> Result<(), Failure> {
    let registered = model.cell_count();
    if n == registered {
        Ok(())
    } else {
        Err(Error::new(ErrorKind::Size,
            format!("n = {n} differs from the {registered} cells given to vbm_model_set_cells; call it first with the same cells"),
        ))
    }
}

/// Marks the last `count` cells given to `vbm_model_set_cells` as this rank's halo: copies of
/// cells other ranks own, which a rotor's coupling may read (the cells next to a disk cell
/// along the normal, of `"velocity": "around"` and `"plane"`) but which are never disk cells,
/// never loaded, never counted. With a one-layer halo that read is partition-invariant. Every
/// array keeps all registered cells (the host fills the halo's velocity; its source is 0).
/// `vbm_model_set_cells` clears it.
/// Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_ORDER (no cells yet), VBM_ERR_SIZE (more than
/// registered), VBM_ERR_INPUT (a floating disk can no longer be located).
///
/// # Safety
/// `m` must be a handle from `vbm_model_create_*` (or NULL).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_halo_cells(m: *mut vbm_model, count: usize) -> c_int {
    guard("vbm_model_set_halo_cells", || {
        model_mut(m)?.set_halo_cells(count)?;
        Ok(())
    })
}

/// Moves rotor `rotor` to a new pose — centre (3 doubles [m]), pitch and bank [deg] — and
/// locates its cells again (re-querying the existing cell index). Returns VBM_OK,
/// VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_INPUT.
///
/// # Safety
/// `centre` must point to 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_rotor_pose(
    m: *mut vbm_model,
    rotor: usize,
    centre: *const f64,
    pitch_deg: f64,
    bank_deg: f64,
) -> c_int {
    guard("vbm_model_set_rotor_pose", || {
        let model = model_mut(m)?;
        let index = rotor_index(model, rotor)?;
        let c = slice(centre, 3, "centre")?;
        model.set_rotor_pose(
            index,
            [c[0], c[1], c[2]],
            pitch_deg.to_radians(),
            bank_deg.to_radians(),
        )?;
        Ok(())
    })
}

/// Sets rotor `rotor`'s hub angular velocity (body rates) `omega` (3 doubles [rad/s], global
/// frame): it enters the velocity triangle and the flap equations (gyroscopic moments). In
/// time (after `vbm_model_advance`) a jump of the rates jumps the flapping rates as the blades
/// keep their angular momentum. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE,
/// VBM_ERR_INPUT (a rate that is not finite; a gimbal without its inertia).
///
/// # Safety
/// `omega` must point to 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_rotor_rates(
    m: *mut vbm_model,
    rotor: usize,
    omega: *const f64,
) -> c_int {
    guard("vbm_model_set_rotor_rates", || {
        let model = model_mut(m)?;
        let index = rotor_index(model, rotor)?;
        let w = slice(omega, 3, "omega")?;
        model.set_rotor_rates(index, [w[0], w[1], w[2]])?;
        Ok(())
    })
}

/// Sets rotor `rotor`'s hub linear acceleration `acceleration` (3 doubles [m/s²], global
/// frame; a load factor n in a pull-up is (n − 1) g upward): the blades feel the apparent
/// gravity g − a (g the configuration's `fluid.gravity`) in their flap equations and in the
/// hub thrust. Since 0.4. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_INPUT (not
/// finite).
///
/// # Safety
/// `acceleration` must point to 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_rotor_acceleration(
    m: *mut vbm_model,
    rotor: usize,
    acceleration: *const f64,
) -> c_int {
    guard("vbm_model_set_rotor_acceleration", || {
        let model = model_mut(m)?;
        let a = slice(acceleration, 3, "acceleration")?;
        model.set_rotor_acceleration(rotor, [a[0], a[1], a[2]])?;
        Ok(())
    })
}

/// Sets rotor `rotor`'s blade pitch: `deg` holds the collective θ0, the cosine and the sine
/// cyclic θ1c, θ1s [deg] (finite). The next `vbm_model_compute_sources` evaluates it there; a
/// trimming rotor's controller goes on from it. Since 0.4. Returns VBM_OK, VBM_ERR_NULL,
/// VBM_ERR_RANGE, VBM_ERR_INPUT (not finite: nothing changes).
///
/// # Safety
/// `deg` must point to 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_rotor_pitch(
    m: *mut vbm_model,
    rotor: usize,
    deg: *const f64,
) -> c_int {
    guard("vbm_model_set_rotor_pitch", || {
        let model = model_mut(m)?;
        let index = rotor_index(model, rotor)?;
        let d = slice(deg, 3, "deg")?;
        let pitch = Pitch {
            collective: d[0].to_radians(),
            cyclic_cos: d[1].to_radians(),
            cyclic_sin: d[2].to_radians(),
        };
        model.set_rotor_pitch(index, pitch)?;
        Ok(())
    })
}

/// Sets rotor `rotor`'s speed `rpm` [rev/min] (finite, > 0): the next
/// `vbm_model_compute_sources` evaluates the blades there and the coefficients count on the
/// new tip speed; an rpm trim goes on from it. Since 0.4. Returns VBM_OK, VBM_ERR_NULL,
/// VBM_ERR_RANGE, VBM_ERR_INPUT (nothing changes).
///
/// # Safety
/// `m` must be a handle from `vbm_model_create_*` (or NULL).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_rotor_speed(
    m: *mut vbm_model,
    rotor: usize,
    rpm: f64,
) -> c_int {
    guard("vbm_model_set_rotor_speed", || {
        let model = model_mut(m)?;
        let index = rotor_index(model, rotor)?;
        model.set_rotor_speed(index, rpm)?;
        Ok(())
    })
}

/// Sets the shaft torque `torque` [N·m] (finite; positive: taken from the rotor) that rotor
/// `rotor`'s drive takes from the next time step on, for a drive whose torque the host sets
/// (`"drive": {"inertia": J, "torque": "host"}`; docs/theory/drive.md). Since 0.4. Returns
/// VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_INPUT (nothing changes).
///
/// # Safety
/// `m` must be a handle from `vbm_model_create_*` (or NULL).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_rotor_drive_torque(
    m: *mut vbm_model,
    rotor: usize,
    torque: f64,
) -> c_int {
    guard("vbm_model_set_rotor_drive_torque", || {
        let model = model_mut(m)?;
        let index = rotor_index(model, rotor)?;
        model.set_rotor_drive_torque(index, torque)?;
        Ok(())
    })
}

/// Changes rotor `rotor` while the run goes on, from a NUL-terminated JSON object of the
/// run-time keys of its configuration section: `rpm`, `pitch`, prescribed `flapping`,
/// `advance_speed` and `trim` (mode, controls, targets, limits, step control; its `target`
/// replaced whole), e.g. `{"trim": {"target": {"ct": 0.007}}}` or
/// `{"trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 120}}}`. Checked as
/// the configuration is (the message names the key and its line) and atomic: a refused
/// update changes nothing. JSON keeps this call stable as keys are added. Since 0.4. Returns
/// VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_UTF8, VBM_ERR_CONFIG.
///
/// # Safety
/// `m` must be a handle from `vbm_model_create_*` (or NULL); `json` a NUL-terminated string
/// (or NULL).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_update_rotor(
    m: *mut vbm_model,
    rotor: usize,
    json: *const c_char,
) -> c_int {
    guard("vbm_model_update_rotor", || {
        let model = model_mut(m)?;
        let index = rotor_index(model, rotor)?;
        model.update_rotor(index, string(json, "json")?)?;
        Ok(())
    })
}

/// Tells vbm that time moves on by `dt` [s] (finite, > 0) before the next
/// `vbm_model_compute_sources`, which integrates the flap equations of every hinged or
/// gimballed rotor over dt on the velocity it is given and returns the sources at the new
/// state (docs/theory/time.md). Without it everything stays steady. From the first call on, the trim
/// moves the pitch only. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_INPUT (a bad dt, a gimbal
/// without its inertia, or computed flapping on fewer than three blades: nothing changes).
///
/// # Safety
/// `m` must be a handle from `vbm_model_create_*` (or NULL).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_advance(m: *mut vbm_model, dt: f64) -> c_int {
    guard("vbm_model_advance", || {
        model_mut(m)?.advance(dt)?;
        Ok(())
    })
}

/// A C callback with its context, callable from Rust.
#[derive(Clone, Copy)]
enum HostSum {
    /// A callback that cannot fail.
    Plain(
        unsafe extern "C" fn(*mut f64, usize, *mut c_void),
        *mut c_void,
    ),
    /// A callback that returns 0 or an error code.
    Checked(
        unsafe extern "C" fn(*mut f64, usize, *mut c_void) -> c_int,
        *mut c_void,
    ),
}

impl HostSum {
    fn call(&self, buffer: &mut [f64]) -> Result<(), String> {
        let (data, n) = (buffer.as_mut_ptr(), buffer.len());
        // SAFETY: the host promised a valid callback; the buffer is valid for its length.
        let code = unsafe {
            match *self {
                HostSum::Plain(sum, ctx) => {
                    sum(data, n, ctx);
                    0
                }
                HostSum::Checked(sum, ctx) => sum(data, n, ctx),
            }
        };
        match code {
            0 => Ok(()),
            code => Err(format!("the host's callback returned {code}")),
        }
    }

    fn into_reducer(self) -> crate::model::Reducer {
        Box::new(move |buffer: &mut [f64]| self.call(buffer))
    }
}

// SAFETY: the callback is only called from the thread that calls the vbm functions of this
// handle (never from worker threads); the host owns `ctx` for the handle's lifetime.
unsafe impl Send for HostSum {}
unsafe impl Sync for HostSum {}

/// Sets the function that sums a buffer of doubles across ranks in place (NULL: serial).
/// vbm calls it for every global quantity, in the same order on every rank, so that every
/// rank holds identical totals and trim angles. Set it right after creating the model, before
/// `vbm_model_set_cells`. `ctx` is passed to every call. Returns VBM_OK, VBM_ERR_NULL.
/// New hosts use `vbm_model_set_allreduce_checked`, whose callback can report a failure.
///
/// # Safety
/// `sum` must be NULL or a function that may be called until the model is destroyed.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_allreduce(
    m: *mut vbm_model,
    sum: vbm_allreduce_fn,
    ctx: *mut c_void,
) -> c_int {
    guard("vbm_model_set_allreduce", || {
        let reducer = sum.map(|sum| HostSum::Plain(sum, ctx).into_reducer());
        model_mut(m)?.set_reducer(reducer);
        Ok(())
    })
}

/// `vbm_model_set_allreduce` with a callback that returns 0 on success or an error code: a
/// failed sum fails the vbm call in progress with VBM_ERR_SYSTEM (the message names the code)
/// on every rank, as a collective operation fails on all of them, and leaves the model as it
/// was before the call (angles, trim controller, time, records). Returns VBM_OK, VBM_ERR_NULL.
/// Since 0.4.
///
/// # Safety
/// `sum` must be NULL or a function that may be called until the model is destroyed.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_allreduce_checked(
    m: *mut vbm_model,
    sum: vbm_allreduce_checked_fn,
    ctx: *mut c_void,
) -> c_int {
    guard("vbm_model_set_allreduce_checked", || {
        let reducer = sum.map(|sum| HostSum::Checked(sum, ctx).into_reducer());
        model_mut(m)?.set_reducer(reducer);
        Ok(())
    })
}

/// Evaluates every rotor at the host's velocity and writes the momentum sources.
///
/// - `velocity`: 3n doubles [m/s]; `density`: n doubles [kg/m³], or NULL for the
///   configuration's density;
/// - `source` (out): 3n doubles, the source per unit volume [N/m³] (add source × volume to an
///   explicit momentum source in newtons); zero outside every disk;
/// - `implicit_coeff` (out, may be NULL): n doubles, ∂(S·n)/∂(u·n) ≤ 0 [kg/(m³·s)].
///
/// n must equal the n of `vbm_model_set_cells`. Nothing is written unless the call succeeds.
/// Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_SIZE, VBM_ERR_ORDER (no cells yet, or a floating disk
/// without geometry), VBM_ERR_INPUT (NaN/Inf velocity or bad density: the message names the
/// cell), VBM_ERR_DIVERGED (after `vbm_model_advance`, flap equations that failed over the
/// time step: nothing changes).
/// A large mesh pays for every cell here; `vbm_model_compute_sources_sparse` pays for the disk
/// cells only.
///
/// # Safety
/// The arrays must hold the stated numbers of values (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_compute_sources(
    m: *mut vbm_model,
    n: usize,
    velocity: *const f64,
    density: *const f64,
    source: *mut f64,
    implicit_coeff: *mut f64,
) -> c_int {
    guard("vbm_model_compute_sources", || {
        let model = model_mut(m)?;
        if model.cell_count() != n && model.cell_count() > 0 {
            return Err(Error::new(
                ErrorKind::Size,
                format!(
                    "n = {n} differs from the {} cells given to vbm_model_set_cells",
                    model.cell_count()
                ),
            ));
        }
        let (velocity, density, source, implicit) =
            host_arrays(n, velocity, density, source, implicit_coeff)?;
        model.compute_sources(velocity, density, source, implicit)?;
        Ok(())
    })
}

/// Writes to `*out` the number of host cells in any rotor's disk (each counted once): the n of
/// `vbm_model_disk_cells` and `vbm_model_compute_sources_sparse`. It changes with
/// `vbm_model_set_cells`, the cell geometry and `vbm_model_set_rotor_pose`.
/// Returns VBM_OK, VBM_ERR_NULL.
///
/// # Safety
/// `out` must point to writable storage.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_disk_cell_count(m: *const vbm_model, out: *mut usize) -> c_int {
    guard("vbm_model_disk_cell_count", || {
        let model = model(m)?;
        let out = out.as_mut().ok_or_else(|| null("out"))?;
        *out = model.disk_cells().len();
        Ok(())
    })
}

/// Writes the n host cells in any rotor's disk to `cells`: 0-based indices into the cells of
/// `vbm_model_set_cells`, ascending, each once. n must equal `vbm_model_disk_cell_count`.
/// Ask again after `vbm_model_set_cells`, a cell geometry or `vbm_model_set_rotor_pose`.
/// Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_SIZE.
///
/// # Safety
/// `cells` must point to n writable values (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_disk_cells(
    m: *const vbm_model,
    cells: *mut usize,
    n: usize,
) -> c_int {
    guard("vbm_model_disk_cells", || {
        let model = model(m)?;
        let disk_cells = model.disk_cells();
        if n != disk_cells.len() {
            return Err(Error::new(ErrorKind::Size,
                format!(
                    "n = {n}, but the disks hold {} cells; size the array with vbm_model_disk_cell_count",
                    disk_cells.len()
                ),
            ));
        }
        slice_mut(cells, n, "cells")?.copy_from_slice(disk_cells);
        Ok(())
    })
}

/// `vbm_model_compute_sources` for the n disk cells only, at a cost that does not grow with the
/// mesh. `cells` is the list `vbm_model_disk_cells` wrote (checked: it changes when a disk
/// moves); entry i of `velocity` (3n), `density` (n, or NULL), `source` (3n) and
/// `implicit_coeff` (n, or NULL) belongs to host cell `cells[i]`. The values are those of the
/// dense call, bit for bit; the host's cells outside the disks get no source.
/// Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_SIZE, VBM_ERR_ORDER (no cells yet, a floating disk
/// without geometry, or `cells` is not the current disk-cell list), VBM_ERR_INPUT.
///
/// # Safety
/// The arrays must hold the stated numbers of values (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_compute_sources_sparse(
    m: *mut vbm_model,
    n: usize,
    cells: *const usize,
    velocity: *const f64,
    density: *const f64,
    source: *mut f64,
    implicit_coeff: *mut f64,
) -> c_int {
    guard("vbm_model_compute_sources_sparse", || {
        let model = model_mut(m)?;
        let cells = slice(cells, n, "cells")?;
        let (velocity, density, source, implicit) =
            host_arrays(n, velocity, density, source, implicit_coeff)?;
        model.compute_sources_sparse(cells, velocity, density, source, implicit)?;
        Ok(())
    })
}

/// The arrays of a source computation for n entries: velocity and source 3n, density and the
/// implicit coefficient n (NULL: none).
///
/// # Safety
/// As for `vbm_model_compute_sources`.
#[allow(clippy::type_complexity)]
unsafe fn host_arrays<'a>(
    n: usize,
    velocity: *const f64,
    density: *const f64,
    source: *mut f64,
    implicit_coeff: *mut f64,
) -> Result<
    (
        &'a [f64],
        Option<&'a [f64]>,
        &'a mut [f64],
        Option<&'a mut [f64]>,
    ),
    Failure,
> {
    let velocity = slice(velocity, values_for(n, 3, "velocity")?, "velocity")?;
    let density = if density.is_null() {
        None
    } else {
        Some(slice(density, n, "density")?)
    };
    let source = slice_mut(source, values_for(n, 3, "source")?, "source")?;
    let implicit = if implicit_coeff.is_null() {
        None
    } else {
        Some(slice_mut(implicit_coeff, n, "implicit_coeff")?)
    };
    Ok((velocity, density, source, implicit))
}

/// Writes the number of rotors to `*out`. Returns VBM_OK, VBM_ERR_NULL.
///
/// # Safety
/// `out` must point to writable storage.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_rotor_count(m: *const vbm_model, out: *mut usize) -> c_int {
    guard("vbm_model_rotor_count", || {
        let model = model(m)?;
        let out = out.as_mut().ok_or_else(|| null("out"))?;
        *out = model.rotor_count();
        Ok(())
    })
}

/// Size in bytes of `vbm_rotor_state` in vbm 0.1 (its fields up to `normal`), what
/// `vbm_model_rotor_state` writes: programs built against that header keep working.
pub const VBM_ROTOR_STATE_SIZE_0_1: usize = 192;

/// Writes the state of rotor `rotor` (0-based) to `*out`: the fields of vbm 0.1 only
/// (`VBM_ROTOR_STATE_SIZE_0_1` bytes, up to `normal`), whatever this library's struct holds
/// beyond them. New programs call `vbm_model_rotor_state_sized(m, rotor, &s, sizeof s)` to
/// get every field their header knows. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE.
///
/// # Safety
/// `out` must point to at least `VBM_ROTOR_STATE_SIZE_0_1` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_rotor_state(
    m: *const vbm_model,
    rotor: usize,
    out: *mut vbm_rotor_state,
) -> c_int {
    guard("vbm_model_rotor_state", || {
        write_rotor_state(m, rotor, out, VBM_ROTOR_STATE_SIZE_0_1)
    })
}

/// Writes the state of rotor `rotor` (0-based) into the `size` bytes at `out`: the first
/// min(size, sizeof(vbm_rotor_state)) bytes of this library's struct, nothing beyond `size`.
/// Pass `sizeof(vbm_rotor_state)` of the header the program was built with; a program built
/// against an older header gets the fields it knows, one built against a newer header gets
/// the fields this library has and its own later fields left as they were. Returns VBM_OK,
/// VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_SIZE (`size` below `VBM_ROTOR_STATE_SIZE_0_1`).
///
/// # Safety
/// `out` must point to `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_rotor_state_sized(
    m: *const vbm_model,
    rotor: usize,
    out: *mut vbm_rotor_state,
    size: usize,
) -> c_int {
    guard("vbm_model_rotor_state_sized", || {
        if size < VBM_ROTOR_STATE_SIZE_0_1 {
            return Err(Error::new(ErrorKind::Size,
                format!(
                    "size = {size} bytes is smaller than any vbm_rotor_state ({VBM_ROTOR_STATE_SIZE_0_1} bytes in vbm 0.1); pass sizeof(vbm_rotor_state)"
                ),
            ));
        }
        write_rotor_state(m, rotor, out, size)
    })
}

/// The state of rotor `rotor`, its first min(`size`, struct size) bytes copied to `out`.
///
/// # Safety
/// `out` must point to `size` writable bytes (or be NULL: an error).
unsafe fn write_rotor_state(
    m: *const vbm_model,
    rotor: usize,
    out: *mut vbm_rotor_state,
    size: usize,
) -> Result<(), Failure> {
    let model = model(m)?;
    let index = rotor_index(model, rotor)?;
    if out.is_null() {
        return Err(null("out"));
    }
    let s = model.rotor_state(index).expect("index checked");
    let l = &s.loads;
    let disk = model.disk(index).expect("index checked");
    let frame = disk.frame();
    let state = vbm_rotor_state {
        thrust: l.thrust,
        torque: l.torque,
        power: l.power,
        mx: l.mx,
        my: l.my,
        ct: l.ct,
        cq: l.cq,
        cp: l.cp,
        cmx: l.cmx,
        cmy: l.cmy,
        collective_deg: s.pitch.collective.to_degrees(),
        cyclic_cos_deg: s.pitch.cyclic_cos.to_degrees(),
        cyclic_sin_deg: s.pitch.cyclic_sin.to_degrees(),
        trim_residual: s.trim_residual,
        trim_iterations: s.trim_iterations as u64,
        disk_cells_local: disk.owned_cells().len() as u64,
        disk_cells_global: l.disk_cells as u64,
        disk_area: l.disk_area,
        centre: frame.centre.coords.into(),
        normal: frame.normal.into(),
        beta0_deg: s.flapping.coning.to_degrees(),
        beta1c_deg: s.flapping.cos.to_degrees(),
        beta1s_deg: s.flapping.sin.to_degrees(),
        h_force: l.h_force,
        y_force: l.y_force,
        inflow: l.inflow,
        beta0_rate_deg_s: s.rates.flap[0].to_degrees(),
        beta1c_rate_deg_s: s.rates.flap[1].to_degrees(),
        beta1s_rate_deg_s: s.rates.flap[2].to_degrees(),
        trim_status: trim_status_code(s.trim_status),
        flap_residual: l.flap_residual.iter().map(|r| r * r).sum::<f64>().sqrt(),
        aero_mx: l.aero_mx,
        aero_my: l.aero_my,
        hub_thrust: l.hub_thrust,
        rpm: s.speed * 60.0 / std::f64::consts::TAU,
        tip_speed_ratio: l.turbine.map_or(0.0, |t| t.tip_speed_ratio),
        cp_wind: l.turbine.map_or(0.0, |t| t.cp),
        ct_wind: l.turbine.map_or(0.0, |t| t.ct),
        shaft_torque: s.shaft_torque,
    };
    let bytes = size.min(std::mem::size_of::<vbm_rotor_state>());
    std::ptr::copy_nonoverlapping(
        (&state as *const vbm_rotor_state).cast::<u8>(),
        out.cast::<u8>(),
        bytes,
    );
    Ok(())
}

/// Names rotor `rotor`'s disk cells instead of its configured selection, for hosts that find
/// their disk cells themselves (a marked zone, a disk-point grid): `cells` holds n 0-based
/// indices into the cells of `vbm_model_set_cells` (ascending, each once) and `areas` the
/// disk area ΔS [m²] each stands for (finite, > 0); each blade element sits at its cell's
/// centre. Located at once if the cells are registered, and again after every
/// `vbm_model_set_cells` and pose change; a refused call changes nothing.
/// Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_INPUT (a bad area, cells out of
/// order or not registered).
///
/// # Safety
/// `cells` and `areas` must hold n values each (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_set_rotor_cells(
    m: *mut vbm_model,
    rotor: usize,
    n: usize,
    cells: *const usize,
    areas: *const f64,
) -> c_int {
    guard("vbm_model_set_rotor_cells", || {
        let model = model_mut(m)?;
        let (cells, areas) = (slice(cells, n, "cells")?, slice(areas, n, "areas")?);
        model.set_rotor_cells(rotor, cells, areas)?;
        Ok(())
    })
}

/// Values per disk cell of `vbm_model_rotor_records`: the disk-loading columns, named by
/// `vbm_record_column_name` (those of `disk_loading.csv` in its order, then the host cell and
/// the cell's share of the rotor).
pub const VBM_RECORD_COLUMNS: usize = 15;

const _: () = assert!(VBM_RECORD_COLUMNS == DISK_RECORD_COLUMNS.len());

/// The name of record column `column` (0-based, below `VBM_RECORD_COLUMNS`), e.g. "psi_deg",
/// or NULL past the last; the string is static.
#[no_mangle]
pub extern "C" fn vbm_record_column_name(column: usize) -> *const c_char {
    RECORD_NAMES
        .get(column)
        .map_or(std::ptr::null(), |s| s.as_ptr())
}

/// The unit of record column `column` ("deg", "N/m", "-" for none), or NULL past the last;
/// the string is static.
#[no_mangle]
pub extern "C" fn vbm_record_column_unit(column: usize) -> *const c_char {
    RECORD_UNITS
        .get(column)
        .map_or(std::ptr::null(), |s| s.as_ptr())
}

/// The record columns' names and units as C strings, from the one list of columns.
static RECORD_NAMES: std::sync::LazyLock<Vec<std::ffi::CString>> =
    std::sync::LazyLock::new(|| c_strings(|c| c.name));
static RECORD_UNITS: std::sync::LazyLock<Vec<std::ffi::CString>> =
    std::sync::LazyLock::new(|| c_strings(|c| c.unit));

fn c_strings(field: fn(&RecordColumn) -> &'static str) -> Vec<std::ffi::CString> {
    DISK_RECORD_COLUMNS
        .iter()
        .map(|c| std::ffi::CString::new(field(c)).expect("no NUL in a column's name"))
        .collect()
}

/// Writes to `*out` the number of rotor `rotor`'s disk cells on this rank (an actuator
/// line's: its elements, the same on every rank): the rows of `vbm_model_rotor_records` and
/// `vbm_model_rotor_cell_forces`. It changes where the disk cells do (`vbm_model_set_cells`, a
/// cell geometry, a pose change).
/// Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE.
///
/// # Safety
/// `out` must point to writable storage.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_rotor_cell_count(
    m: *const vbm_model,
    rotor: usize,
    out: *mut usize,
) -> c_int {
    guard("vbm_model_rotor_cell_count", || {
        let model = model(m)?;
        let index = rotor_index(model, rotor)?;
        let out = out.as_mut().ok_or_else(|| null("out"))?;
        *out = model.records(index).expect("index checked").len();
        Ok(())
    })
}

/// Writes rotor `rotor`'s blade-element records of the last evaluation, one row of
/// `VBM_RECORD_COLUMNS` values per disk cell on this rank (row-major: cell k's column j at
/// `records[k * VBM_RECORD_COLUMNS + j]`), in the columns' units. n is the number of rows
/// (`vbm_model_rotor_cell_count`). Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_SIZE.
///
/// # Safety
/// `records` must point to n × VBM_RECORD_COLUMNS writable values (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_rotor_records(
    m: *const vbm_model,
    rotor: usize,
    n: usize,
    records: *mut f64,
) -> c_int {
    guard("vbm_model_rotor_records", || {
        let model = model(m)?;
        let rows = rotor_rows(model, rotor, n)?;
        let values = values_for(n, VBM_RECORD_COLUMNS, "records")?;
        let out = slice_mut(records, values, "records")?;
        for (row, record) in out.chunks_mut(VBM_RECORD_COLUMNS).zip(rows) {
            for (value, column) in row.iter_mut().zip(&DISK_RECORD_COLUMNS) {
                *value = (column.value)(record);
            }
        }
        Ok(())
    })
}

/// Writes the force on the blades [N] (global frame, 3 per cell) of each of rotor `rotor`'s n
/// disk cells on this rank in the last evaluation, in the order of its records; the fluid
/// received the opposite. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_SIZE.
///
/// # Safety
/// `forces` must point to 3n writable values (or be NULL with n = 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_rotor_cell_forces(
    m: *const vbm_model,
    rotor: usize,
    n: usize,
    forces: *mut f64,
) -> c_int {
    guard("vbm_model_rotor_cell_forces", || {
        let model = model(m)?;
        rotor_rows(model, rotor, n)?;
        let index = rotor_index(model, rotor)?;
        let cell_forces = model.cell_forces(index).expect("index checked");
        let out = slice_mut(forces, values_for(n, 3, "forces")?, "forces")?;
        for (out, force) in out.chunks_mut(3).zip(cell_forces) {
            out.copy_from_slice(force.as_slice());
        }
        Ok(())
    })
}

/// Writes actuator line `rotor`'s elements of the last evaluation: where each element's force
/// acts (`positions`, 3 × n values \[m], the element order of `vbm_model_rotor_records`, n from
/// `vbm_model_rotor_cell_count`) and each blade's root thrust \[N], flap and lag moments \[N·m]
/// (`blade_loads`, 3 × `blades` values, zero before the first evaluation). Returns VBM_OK,
/// VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_SIZE, VBM_ERR_INPUT (a disk rotor).
///
/// # Safety
/// `positions` must point to 3n writable values and `blade_loads` to 3 × `blades` (either may
/// be NULL with a count of 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_rotor_line_elements(
    m: *const vbm_model,
    rotor: usize,
    n: usize,
    positions: *mut f64,
    blades: usize,
    blade_loads: *mut f64,
) -> c_int {
    guard("vbm_model_rotor_line_elements", || {
        let model = model(m)?;
        rotor_rows(model, rotor, n)?;
        let index = rotor_index(model, rotor)?;
        let Some((at, loads)) = model.line_elements(index) else {
            return Err(Error::input(format!(
                "rotor {rotor} is a disk; only an actuator line (\"actuator\": \"line\") has elements"
            )));
        };
        let count = model.rotors()[index].blades() as usize;
        if blades != count {
            return Err(Error::size(format!(
                "blades = {blades}, but rotor {rotor} has {count}"
            )));
        }
        let out = slice_mut(positions, values_for(n, 3, "positions")?, "positions")?;
        for (out, x) in out.chunks_mut(3).zip(at) {
            out.copy_from_slice(x.coords.as_slice());
        }
        let out = slice_mut(
            blade_loads,
            values_for(blades, 3, "blade_loads")?,
            "blade_loads",
        )?;
        out.fill(0.0);
        for (out, b) in out.chunks_mut(3).zip(loads) {
            out.copy_from_slice(&[b.thrust, b.flap_moment, b.lag_moment]);
        }
        Ok(())
    })
}

/// Rotor `rotor`'s records after checking that the host sized its array for all n of them.
fn rotor_rows(model: &Model, rotor: usize, n: usize) -> Result<&[DiskRecord], Failure> {
    let index = rotor_index(model, rotor)?;
    let records = model.records(index).expect("index checked");
    if n != records.len() {
        return Err(Error::size(format!(
            "n = {n}, but rotor {rotor} has {} disk cells on this rank; size the array with vbm_model_rotor_cell_count",
            records.len()
        )));
    }
    Ok(records)
}

/// Writes rotor `rotor`'s disk loading of the last evaluation (this rank's cells) as CSV to
/// `path`. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_RANGE, VBM_ERR_UTF8, VBM_ERR_IO.
///
/// # Safety
/// `path` must be a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_write_disk_loading_csv(
    m: *const vbm_model,
    rotor: usize,
    path: *const c_char,
) -> c_int {
    guard("vbm_model_write_disk_loading_csv", || {
        let model = model(m)?;
        let index = rotor_index(model, rotor)?;
        let path = string(path, "path")?;
        let name = model.rotors()[index].name();
        let rows = model
            .records(index)
            .expect("index checked")
            .iter()
            .map(|r| (name, r));
        output::write_disk_loading_csv(Path::new(path), rows)?;
        Ok(())
    })
}

/// Writes rotor `rotor`'s trim history as CSV to `path`. Returns as
/// `vbm_model_write_disk_loading_csv`.
///
/// # Safety
/// `path` must be a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn vbm_model_write_trim_history_csv(
    m: *const vbm_model,
    rotor: usize,
    path: *const c_char,
) -> c_int {
    guard("vbm_model_write_trim_history_csv", || {
        let model = model(m)?;
        let index = rotor_index(model, rotor)?;
        let path = string(path, "path")?;
        let name = model.rotors()[index].name();
        let rows = model
            .trim_history(index)
            .expect("index checked")
            .iter()
            .map(|t| (name, t));
        output::write_trim_history_csv(Path::new(path), rows)?;
        Ok(())
    })
}

/// Writes every rotor's run-time state and the clock (pitch, flapping and its rates, body
/// rates, trim controller, pose, time) as versioned JSON into `buf`, NUL-terminated, for the
/// host's checkpoint. `*len` receives the bytes the state needs, the NUL included; with `buf`
/// NULL only `*len` is set (ask, allocate, call again). A `cap` below `*len` writes nothing and
/// returns VBM_ERR_SIZE. The mesh (cells, geometry, named disk cells, halo) is not in it: a
/// restarted host registers it again. Returns VBM_OK, VBM_ERR_NULL, VBM_ERR_SIZE. Since 0.4.
///
/// # Safety
/// `m` must be a handle from `vbm_model_create_*` (or NULL); `len` must be writable (or
/// NULL); `buf` must point to `cap` writable bytes (or be NULL).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_save_state(
    m: *const vbm_model,
    buf: *mut c_char,
    cap: usize,
    len: *mut usize,
) -> c_int {
    guard("vbm_model_save_state", || {
        let model = model(m)?;
        let len = len.as_mut().ok_or_else(|| null("len"))?;
        let state = model.save_state();
        let needed = state.len() + 1;
        *len = needed;
        if buf.is_null() {
            return Ok(());
        }
        if cap < needed {
            return Err(Error::size(format!(
                "the state needs {needed} bytes (with its NUL), but the buffer holds {cap}; call with buf NULL to ask for the size"
            )));
        }
        let out = slice_mut(buf.cast::<u8>(), needed, "buf")?;
        out[..state.len()].copy_from_slice(state.as_bytes());
        out[state.len()] = 0;
        Ok(())
    })
}

/// Puts back a state that `vbm_model_save_state` wrote (NUL-terminated JSON) on a model made
/// from the same configuration, after the host registered its cells again: the next
/// `vbm_model_compute_sources` equals that of the run that saved it, bit for bit. A state of
/// other rotors (their number, names, blades, radii, stations, airfoils, rotor speed) is
/// refused naming the first difference; a refused state changes nothing. Returns VBM_OK,
/// VBM_ERR_NULL, VBM_ERR_UTF8, VBM_ERR_INPUT. Since 0.4.
///
/// # Safety
/// `m` must be a handle from `vbm_model_create_*` (or NULL); `json` a NUL-terminated string
/// (or NULL).
#[no_mangle]
pub unsafe extern "C" fn vbm_model_restore_state(m: *mut vbm_model, json: *const c_char) -> c_int {
    guard("vbm_model_restore_state", || {
        let model = model_mut(m)?;
        model.restore_state(string(json, "json")?)?;
        Ok(())
    })
}

/// Copies the message of the calling thread's last failure into `buf` (at most `len` bytes
/// including the terminating NUL; always NUL-terminated when `len` > 0) and returns the
/// message's full length in bytes, as snprintf does. `buf` may be NULL when `len` is 0.
///
/// # Safety
/// `buf` must point to `len` writable bytes (or be NULL with `len` 0).
#[no_mangle]
pub unsafe extern "C" fn vbm_last_error_message(buf: *mut c_char, len: usize) -> usize {
    let message = LAST_ERROR.with(|e| e.borrow().clone());
    if !buf.is_null() && len > 0 {
        let bytes = message.as_bytes();
        let copied = bytes.len().min(len - 1);
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf.cast::<u8>(), copied);
        *buf.add(copied) = 0;
    }
    message.len()
}

/// The library version, e.g. "0.1.0" (a static NUL-terminated string).
#[no_mangle]
pub extern "C" fn vbm_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model of one embedded actuator disk (R = 1 m, uniform CT), created through the C API;
    /// the caller destroys it.
    fn actuator_disk() -> *mut vbm_model {
        let json = std::ffi::CString::new(
            r#"{"rotors": [{"name": "d", "centre": [0, 0, 0], "tip_radius": 1, "blades": 2,
                "rpm": 300, "thickness": 0.1, "loading": "prescribed",
                "prescribed": {"uniform_ct": 0.004}}]}"#,
        )
        .unwrap();
        let mut m = std::ptr::null_mut();
        // SAFETY: a valid NUL-terminated string, a NULL base folder and a handle slot.
        let status =
            unsafe { vbm_model_create_from_string(json.as_ptr(), std::ptr::null(), &mut m) };
        assert_eq!(status, VBM_OK);
        m
    }

    /// A message of the Rust method ("set_cells: …") is not prefixed twice.
    #[test]
    fn a_message_names_the_c_function_once() {
        let m = actuator_disk();
        let (centres, volumes) = ([0.0f64; 3], [-1.0f64]);
        // SAFETY: a live handle and arrays of one cell.
        let status = unsafe { vbm_model_set_cells(m, 1, centres.as_ptr(), volumes.as_ptr()) };
        let message = LAST_ERROR.with(|e| e.borrow().clone());
        // SAFETY: the handle is live and destroyed once.
        unsafe { vbm_model_destroy(m) };
        assert_ne!(status, VBM_OK);
        assert_eq!(
            message,
            "vbm_model_set_cells: cell 0 has volume -1; volumes must be finite and > 0"
        );
    }

    #[test]
    fn a_panic_becomes_a_status_and_a_message_and_does_not_unwind() {
        let status = guard("vbm_test", || panic!("boom at cell {}", 7));
        assert_eq!(status, VBM_ERR_PANIC);
        let message = LAST_ERROR.with(|e| e.borrow().clone());
        assert_eq!(
            message,
            "vbm_test: internal error (please report it): boom at cell 7"
        );
        let status = guard("vbm_test", || Err(Error::size("3 values for 2 cells")));
        assert_eq!(status, VBM_ERR_SIZE);
        assert_eq!(
            LAST_ERROR.with(|e| e.borrow().clone()),
            "vbm_test: 3 values for 2 cells"
        );
    }

    /// The 0.1 size constant is the struct's size until a field is appended.
    #[test]
    fn the_0_1_state_size_is_a_prefix_of_the_struct() {
        assert!(std::mem::size_of::<vbm_rotor_state>() >= VBM_ROTOR_STATE_SIZE_0_1);
        assert_eq!(
            std::mem::offset_of!(vbm_rotor_state, normal) + 24,
            VBM_ROTOR_STATE_SIZE_0_1
        );
    }

    /// Counts whose array sizes overflow are size errors, not undefined behaviour.
    #[test]
    fn overflowing_counts_are_size_errors() {
        let m = actuator_disk();
        let values = [0.0f64; 3];
        // SAFETY: a live handle; the huge counts are refused before any pointer is read.
        unsafe {
            let n = usize::MAX / 2;
            assert_eq!(
                vbm_model_set_cells(m, n, values.as_ptr(), values.as_ptr()),
                VBM_ERR_SIZE
            );
            let message = LAST_ERROR.with(|e| e.borrow().clone());
            assert!(message.contains("overflow"), "{message}");
            assert_eq!(
                vbm_model_set_cells(m, usize::MAX / 8, values.as_ptr(), values.as_ptr()),
                VBM_ERR_SIZE
            );
            vbm_model_destroy(m);
        }
    }

    /// The state carries the disk's current centre and unit normal (what a host needs to
    /// apply the implicit coefficient along n): pitch 30° about y turns +z into
    /// (sin 30°, 0, cos 30°).
    #[test]
    fn rotor_state_gives_the_current_centre_and_normal() {
        let m = actuator_disk();
        let mut state = vbm_rotor_state::default();
        // SAFETY: a live handle, a 3-value centre and a state to write.
        unsafe {
            assert_eq!(vbm_model_rotor_state(m, 0, &mut state), VBM_OK);
            assert_eq!((state.centre, state.normal), ([0.0; 3], [0.0, 0.0, 1.0]));
            let centre = [1.0, -2.0, 0.5];
            assert_eq!(
                vbm_model_set_rotor_pose(m, 0, centre.as_ptr(), 30.0, 0.0),
                VBM_OK
            );
            assert_eq!(vbm_model_rotor_state(m, 0, &mut state), VBM_OK);
            vbm_model_destroy(m);
        }
        assert_eq!(state.centre, [1.0, -2.0, 0.5]);
        let expected = [0.5, 0.0, 3f64.sqrt() / 2.0];
        for (got, want) in state.normal.iter().zip(expected) {
            assert!((got - want).abs() < 1e-15, "{:?}", state.normal);
        }
    }
}
