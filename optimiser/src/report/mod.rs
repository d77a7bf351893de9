//! Rendering a finished study, and nothing more: the table on stdout ([`print()`]), the JSON
//! and CSV files ([`write()`], [`write_histories`]), and the report a person reads
//! ([`write_report`]) with its figures. Everything shown comes computed in
//! [`results`](crate::results); nothing here simulates. Every file is written atomically.

mod console;
mod document;
mod figures;
mod files;
mod frequency;
mod html;
pub mod style;

pub use console::print;
pub use document::write_report;
pub use files::{write, write_histories};
pub use frequency::{frequency_response, write_frequency_response};
