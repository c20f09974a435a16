//! The drive behind the two-way host link (feature `protocol`): requests in, answers
//! and telemetry out, parameters set at run time and kept in a flash store.
//!
//! The board runs [`control_period`] (the requests under the bounded-work rule, the
//! [`Service`]'s tick and telemetry) in its control task; the host crate's tests run the same
//! code over a loopback transport.

mod answer;
mod faults;
mod period;
mod prepared;
mod service;
mod settings;
mod store;
mod wire;

pub use answer::{Answer, Deferred};
pub use faults::FaultLog;
pub use period::{
    Outgoing, Period, SET_PARAMS_PER_PERIOD, TELEMETRY_RESERVE, control_period, serve_requests,
    swap_prepared,
};
pub use prepared::{Built, Prepared};
pub use service::{BoardInfo, Service, confirm_rule};
pub use settings::Settings;
pub use store::{
    Flash, FlashError, Loaded, ParamStore, RECORD_MAX, RamFlash, STORE_FORMAT, StoreError,
};
pub use wire::{apply_group, group_of};
