//! The physics of a rotor on its located disk: the blade element of one disk cell, the loads
//! and coefficients summed from the applied forces, the flap equation's balance and hub
//! moments, the flap equations in time, and the trim controller. Uses [`crate::disk`] and the
//! layers below it; the model drives it.

pub mod actuator_line;
pub mod blade_element;
pub mod blade_flap;
pub mod drive;
pub mod flap;
pub mod flap_dynamics;
pub mod loads;
pub mod motion;
pub mod record;
pub mod table_disk;
pub mod trim;

pub use actuator_line::BladeLoads;
pub use blade_element::CellResult;
pub use flap::{FlapAngles, FlapMoments, FLAP_LIMIT};
pub use loads::{PropellerCoefficients, RotorLoads};
pub use motion::{Controls, HubRates, Rates};
pub use record::{DiskRecord, RecordColumn, DISK_RECORD_COLUMNS};
pub use trim::{Trim, TrimRecord, TrimStatus};
