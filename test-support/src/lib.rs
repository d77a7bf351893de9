//! Test-side code shared by the workspace's tests, benchmarks and examples (a dev-dependency
//! only, never shipped): [`fmu_file`], which `seat.fmu` they load (`SEAT_FMU`, or one
//! assembled from the library cargo built for the run); [`capi`], a small FMI 2.0 master
//! over the raw C API that captures what the FMU logs; [`paper`], the paper's model typed
//! in again, sharing no code with the crate's model.

pub mod capi;
pub mod fmu_file;
pub mod paper;
