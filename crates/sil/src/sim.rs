//! The simulation: reference paths, controllers behind one trait, the closed loop against
//! the plant, fault injection, and the recorded trace. Reading order: [`path`] (where the
//! robot should be) → [`trace`] (what a run records) →
//! [`law`] (the controller as the loop sees it) → [`closed_loop`] (one period: sense,
//! control, actuate, record) → [`inject`] (a fault case as a loop hook).

pub mod closed_loop;
pub mod inject;
pub mod law;
pub mod path;
pub mod trace;
