//! Everything a run writes: `report.md` and its sections, `metrics.json`, `findings.json`,
//! the figures, the CSV traces and the firmware's replay files, each atomically.
//!
//! Reading order (a module uses only those before it): [`status`] and [`table`] (how a
//! finding and a table cell are shown) → [`anchor`] (links to headings) → [`summary`]
//! (the report's first section) → [`markdown`] (the report and its JSON) → the sections
//! ([`agreement`], [`faults`], [`firmware`], [`soak`], [`studies`], [`budget`]) →
//! [`plots`] (the figures) → [`replay`] (controller inputs for the firmware) → [`write`]
//! (all files of a run).

pub mod agreement;
pub mod anchor;
pub mod budget;
pub mod faults;
pub mod firmware;
pub mod markdown;
pub mod plots;
pub mod replay;
pub mod soak;
pub mod status;
pub mod studies;
pub mod summary;
pub mod table;
pub mod write;

pub use markdown::{
    PLACEHOLDER, PresetReport, Report, findings_json, headline_table, metrics_json, render_markdown,
};
pub use write::{ReportError, write_outputs};
