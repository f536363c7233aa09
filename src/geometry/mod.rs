//! Geometry of disks and cells: the disk frame (hub, axes, normal, rotation sense, azimuth)
//! and the host cells' shapes with the exact cut of a disk through them (parry3d BVH).
//! Uses only [`crate::util`].

pub mod cells;
pub mod frames;

pub use cells::{CellGeometry, Cut};
pub use frames::{DiskFrame, DiskPosition, RotationSense};
