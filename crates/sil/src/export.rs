//! Files for other tools written from a scenario: the board's parameter file
//! ([`board`], for `ndo-smc-ctl load`), with its floats printed as the `f32` they are
//! ([`shortest`], which the host's `get` and `load` use too).

pub mod board;
pub mod shortest;
