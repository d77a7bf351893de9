//! Results: the table on stdout ([`print`]), the JSON and CSV files ([`write`]), and the
//! report a person reads ([`write_report`]): figures of the time histories, the GA's
//! convergence and the objective over the bounds, and the paper's tables with ours beside them.

mod console;
mod data;
mod document;
mod figures;
mod files;

pub use console::print;
pub use data::{collect, HeatMap, Peak, StudyReport, Traces};
pub use document::write_report;
pub use files::write;
