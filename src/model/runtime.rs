//! What each rotor carries from call to call: its run-time state (the angles and rates it is
//! flown at, the advance speed, the trim controller, the flap equations' kept Jacobian, the
//! clamping counts) and what its last evaluation gave (per disk cell the force, implicit
//! coefficient and blade-element record; the loads). Owned by the model; the state is what a
//! host steers and what a restart would put back, the last evaluation what it reads.

use crate::airfoil::ClampCounts;
use crate::disk::{Disk, DiskCell};
use crate::physics::actuator_line::{BladeKernel, BladeLoads, CellSpan};
use crate::physics::blade_flap::BladeFlap;
use crate::physics::drive::DriveState;
use crate::physics::flap_dynamics::Jacobian;
use crate::physics::loads::RotorLoads;
use crate::physics::motion::{Controls, DiskLoad, Rates};
use crate::physics::record::DiskRecord;
use crate::physics::trim::{RevolutionAverage, Trim};
use crate::rotor::{Flapping, Rotor};
use crate::util::math::{Point3, Real, Vector3};

/// One rotor's run-time state.
#[derive(Clone, Debug)]
pub(crate) struct RotorRuntime {
    /// Current blade pitch, flapping and rates.
    pub controls: Controls,
    /// Flight speed along the axis for J and η [m/s]: the host's (e.g. the free stream's
    /// axial component), else the configuration's `advance_speed`.
    pub advance_speed: Option<Real>,
    /// The trim controller.
    pub trim: Trim,
    /// The Jacobian of the flap equations' last time step, for the next.
    pub flap_jacobian: Option<Jacobian>,
    /// The drive's controller memory (unused without a drive).
    pub drive: DriveState,
    /// Table clamping counted over all evaluations.
    pub clamp_counts: ClampCounts,
    /// An actuator line's blade 0 azimuth at the model's time \[rad] (unused by a disk).
    pub azimuth: Real,
    /// A hinged actuator line's blades, each its own flap angle and rate at the model's time
    /// (blade by blade; empty until its first step, which starts them from `controls`).
    pub blade_flaps: Vec<BladeFlap>,
    /// An actuator line's trim outputs integrated since its controller's last update.
    pub revolution: RevolutionAverage,
    /// An actuator line's filtered lifting-line correction of each element's velocity for its
    /// next step \[m/s] (empty without the correction, or before its first step).
    pub line_correction: Vec<Vector3>,
}

impl RotorRuntime {
    /// The state before any evaluation: the configured pitch, flapping and trim, the hub at
    /// rest under `gravity` (global [m/s²]).
    pub fn new(rotor: &Rotor, gravity: Vector3) -> Self {
        RotorRuntime {
            controls: Controls {
                pitch: rotor.pitch,
                flapping: rotor.flap.initial,
                speed: rotor.omega,
                rates: Rates {
                    gravity,
                    ..Rates::default()
                },
                disk_load: DiskLoad::default(),
            },
            advance_speed: rotor.advance_speed,
            trim: Trim::new(rotor.trim),
            flap_jacobian: None,
            drive: DriveState::default(),
            clamp_counts: ClampCounts::default(),
            azimuth: 0.0,
            blade_flaps: Vec::new(),
            revolution: RevolutionAverage::default(),
            line_correction: Vec::new(),
        }
    }
}

/// What a `compute_sources` call may change of one rotor's run-time state, as it was before
/// the call: put back when the call fails.
#[derive(Clone, Debug, Default)]
pub(crate) struct RuntimeMark {
    controls: Controls,
    flap_jacobian: Option<Jacobian>,
    drive: DriveState,
    clamp_counts: ClampCounts,
    azimuth: Real,
    blade_flaps: Vec<BladeFlap>,
    revolution: RevolutionAverage,
    line_correction: Vec<Vector3>,
    trim_updates: u64,
    trim_calls: u64,
    /// Trim history records (the call only appends; pruning waits for its success).
    trim_records: usize,
}

impl RuntimeMark {
    /// Marks `runtime` now (reusing the mark's buffer).
    pub fn set(&mut self, runtime: &RotorRuntime) {
        self.controls = runtime.controls;
        self.flap_jacobian = runtime.flap_jacobian;
        self.drive = runtime.drive;
        self.clamp_counts = runtime.clamp_counts;
        self.azimuth = runtime.azimuth;
        self.blade_flaps.clone_from(&runtime.blade_flaps);
        self.revolution.clone_from(&runtime.revolution);
        self.line_correction.clone_from(&runtime.line_correction);
        self.trim_updates = runtime.trim.updates;
        self.trim_calls = runtime.trim.calls;
        self.trim_records = runtime.trim.history.len();
    }

    /// Puts `runtime` back as it was at the mark.
    pub fn restore(&self, runtime: &mut RotorRuntime) {
        runtime.controls = self.controls;
        runtime.flap_jacobian = self.flap_jacobian;
        runtime.drive = self.drive;
        runtime.clamp_counts = self.clamp_counts;
        runtime.azimuth = self.azimuth;
        runtime.blade_flaps.clone_from(&self.blade_flaps);
        runtime.revolution.clone_from(&self.revolution);
        runtime.line_correction.clone_from(&self.line_correction);
        runtime.trim.updates = self.trim_updates;
        runtime.trim.calls = self.trim_calls;
        runtime.trim.history.truncate(self.trim_records);
    }
}

/// What one rotor's last evaluation gave.
#[derive(Clone, Debug, Default)]
pub(crate) struct LastEvaluation {
    /// Force on the blades of each disk cell [N] (order of the disk; an actuator line's: the
    /// spread forces of its elements on the cells around them).
    pub forces: Vec<Vector3>,
    /// ∂(S·n)/∂(u·n) of each disk cell (0 unless requested).
    pub implicit: Vec<Real>,
    /// Blade-element state of each disk cell.
    pub records: Vec<DiskRecord>,
    /// The rotor's loads.
    pub loads: RotorLoads,
    /// The airfoil lookups of the evaluation the loads are from, over all ranks, and those
    /// clamped.
    pub clamps: ClampCounts,
    /// An actuator line's elements (blade by blade, root to tip): their blade-element state
    /// and where their forces act \[m] (none for a disk).
    pub elements: Vec<DiskRecord>,
    pub positions: Vec<Point3>,
    /// An actuator line's elements as the blade element evaluates them (none for a disk).
    pub element_cells: Vec<DiskCell>,
    /// An actuator line's element forces on the blades \[N] (none for a disk), and each over
    /// its kernel's global Σw, as it is spread.
    pub element_forces: Vec<Vector3>,
    pub scaled_forces: Vec<Vector3>,
    /// Per blade of an actuator line, the cells its force kernels touch on this rank with
    /// their weights, and its kernels: the elements' spacing Δ \[m], the force kernel and the
    /// velocity reading's where it is narrower (none for a disk).
    pub spans: Vec<Vec<CellSpan>>,
    /// An actuator line's cells with a force (indices into the disk's, each once), and which
    /// cells are among them (none for a disk): a step writes and clears only these.
    pub touched: Vec<u32>,
    pub marked: Vec<bool>,
    pub kernels: Vec<(Vector3, BladeKernel, Option<BladeKernel>)>,
    /// An actuator line's blade root loads (none for a disk).
    pub blades: Vec<BladeLoads>,
    /// An actuator line's velocity [m/s] and density [kg/m³] read at each element (none for a
    /// disk).
    pub element_flows: Vec<(Vector3, Real)>,
    /// Per blade of an actuator line, the pitch, flapping and rates its elements are evaluated
    /// at: the rotor's own, or (computed flapping) the blade's own flap angle and rate as its
    /// coning and coning rate (none for a disk).
    pub blade_controls: Vec<Controls>,
    /// Buffers of one blade for the filtered lifting-line correction: span stations \[m],
    /// chords \[m], bound circulations \[m²/s] and the correction \[m/s] (none for a disk).
    pub stations: Vec<Real>,
    pub chords: Vec<Real>,
    pub circulation: Vec<Vector3>,
    pub induction: Vec<Vector3>,
    /// The multi-blade flapping and rates [rad, rad/s] at the middle of the step of an
    /// actuator line with computed flapping, which its loads are taken at (none otherwise).
    pub line_flapping: Option<(Flapping, [Real; 3])>,
}

impl LastEvaluation {
    /// Sizes the per-cell buffers for `disk`; the records start with each cell's geometry.
    pub fn resize(&mut self, disk: &Disk) {
        let n = disk.cells().len();
        self.forces = vec![Vector3::zeros(); n];
        // The cells of another disk: the forces are all zero.
        self.touched.clear();
        self.marked = match disk.line() {
            Some(_) => vec![false; n],
            None => Vec::new(),
        };
        self.implicit = vec![0.0; n];
        self.records = disk
            .cells()
            .iter()
            .map(|c| DiskRecord {
                cell: c.cell,
                r: c.r,
                psi: c.psi,
                area: c.area,
                share: c.share,
                ..DiskRecord::default()
            })
            .collect();
    }
}
