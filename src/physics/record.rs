//! The disk-loading record of one disk cell and its columns: the blade-element state an
//! evaluation leaves, and the one list of column names and units that every output of it
//! uses (the CSV table, the Python structured array, the VTK point fields).

use crate::util::math::Real;

/// The blade-element state of a disk cell (`docs/theory/blade-element.md`), for output.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiskRecord {
    /// Host cell index.
    pub cell: usize,
    /// Radius \[m].
    pub r: Real,
    /// Azimuth \[rad].
    pub psi: Real,
    /// Effective blade pitch θ(r, ψ) \[rad]: collective, twist, cyclic and pitch–flap coupling.
    pub pitch: Real,
    /// Angle of attack \[rad].
    pub alpha: Real,
    /// Inflow angle φ \[rad].
    pub phi: Real,
    /// Mach number.
    pub mach: Real,
    /// Reynolds number.
    pub reynolds: Real,
    /// Lift coefficient after the loss factor.
    pub cl: Real,
    /// Drag coefficient after the loss factor and the floor.
    pub cd: Real,
    /// Tip (and root) loss factor F.
    pub loss_factor: Real,
    /// Thrust force per unit span of one blade [N/m].
    pub dt: Real,
    /// In-plane (drag) force per unit span of one blade [N/m].
    pub dq: Real,
    /// Disk area of the cell \[m²].
    pub area: Real,
    /// The cell's share of the rotor, N_b·ΔS/(2πr) \[m]: the cell's thrust is `dt · share`, its
    /// torque `dq · r · share` ([`crate::disk::disk_area_share`]).
    pub share: Real,
}

/// One column of the disk-loading records: its name (with the unit where the value carries
/// one in its name, `psi_deg`), unit, meaning and value.
#[derive(Clone, Copy, Debug)]
pub struct RecordColumn {
    /// Column name, as in the CSV header and the Python field.
    pub name: &'static str,
    /// Unit (`-` for none).
    pub unit: &'static str,
    /// What it is.
    pub meaning: &'static str,
    /// Whether the disk-loading CSV has it (the CSV's columns are fixed: the host cell and the
    /// share are not in it).
    pub in_csv: bool,
    /// The value of a record in this column's unit.
    pub value: fn(&DiskRecord) -> Real,
}

/// The disk-loading columns, in the order of the CSV (whose first column, the rotor's name, is
/// not a record's) and then those the CSV leaves out.
pub const DISK_RECORD_COLUMNS: [RecordColumn; 15] = [
    column("r", "m", "radius of the blade element", |d| d.r),
    column("psi_deg", "deg", "azimuth ψ", |d| d.psi.to_degrees()),
    column("alpha_deg", "deg", "angle of attack α", |d| {
        d.alpha.to_degrees()
    }),
    column("phi_deg", "deg", "inflow angle φ", |d| d.phi.to_degrees()),
    column("mach", "-", "Mach number", |d| d.mach),
    column("reynolds", "-", "Reynolds number", |d| d.reynolds),
    column("cl", "-", "lift coefficient after the loss factor", |d| {
        d.cl
    }),
    column(
        "cd",
        "-",
        "drag coefficient after the loss factor and the floor",
        |d| d.cd,
    ),
    column("loss_factor", "-", "tip (and root) loss factor F", |d| {
        d.loss_factor
    }),
    column("dt", "N/m", "thrust per unit span of one blade dT'", |d| {
        d.dt
    }),
    column(
        "dq",
        "N/m",
        "in-plane force per unit span of one blade dQ'",
        |d| d.dq,
    ),
    column("area", "m²", "disk area ΔS of the cell", |d| d.area),
    column("pitch_deg", "deg", "effective blade pitch θ", |d| {
        d.pitch.to_degrees()
    }),
    RecordColumn {
        in_csv: false,
        ..column("cell", "-", "host cell index", |d| d.cell as Real)
    },
    RecordColumn {
        in_csv: false,
        ..column(
            "share",
            "m",
            "the cell's share of the rotor N_b·ΔS/(2πr)",
            |d| d.share,
        )
    },
];

const fn column(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    value: fn(&DiskRecord) -> Real,
) -> RecordColumn {
    RecordColumn {
        name,
        unit,
        meaning,
        in_csv: true,
        value,
    }
}
