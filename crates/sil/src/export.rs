//! Files for other tools written from a scenario: the board's parameter file
//! ([`board`], for `ndo-smc-ctl load`).

pub mod board;
