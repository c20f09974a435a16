//! What to test and within which limits, checked against the board's own; why a test
//! stopped without a result.

use ndo_smc_app::{OPEN_LOOP_MAX_S, OPEN_LOOP_TORQUE_MAX};

use crate::HostError;

/// Which wheels to test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wheel {
    /// The right wheel (index 0).
    Right,
    /// The left wheel (index 1).
    Left,
    /// Both, right first.
    Both,
}

impl Wheel {
    pub(super) fn indices(self) -> &'static [usize] {
        match self {
            Wheel::Right => &[0],
            Wheel::Left => &[1],
            Wheel::Both => &[0, 1],
        }
    }
}

/// The wheel's name as messages say it.
pub fn side_name(i: usize) -> &'static str {
    if i == 0 { "right" } else { "left" }
}

/// The test's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Open-loop torque \[N m\]: in (0, [`OPEN_LOOP_TORQUE_MAX`]].
    pub torque: f32,
    /// Length of each wheel's test \[s\]: in (0, [`OPEN_LOOP_MAX_S`]].
    pub time_s: f64,
    /// Speed at which the test stops \[rad/s\]: > 0.
    pub max_speed: f64,
    /// Which wheels.
    pub wheels: Wheel,
    /// Save the parameters on the board at the end (`SaveParams`).
    pub save: bool,
}

impl Default for Options {
    /// 0.3 N m for 1.5 s, stopping at 5 rad/s, both wheels, saved.
    fn default() -> Self {
        Self {
            torque: 0.3,
            time_s: 1.5,
            max_speed: 5.0,
            wheels: Wheel::Both,
            save: true,
        }
    }
}

/// Why commissioning stopped without a result.
#[derive(Debug, thiserror::Error)]
pub enum CommissionError {
    /// An option is out of range; names it.
    #[error("{field}: {reason}")]
    Option {
        /// The option (`--torque`, `--time`, `--max-speed`).
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The link or the board's answer failed (the test was stopped).
    #[error(transparent)]
    Host(#[from] HostError),
    /// The wheel did not turn.
    #[error(
        "{side} wheel did not move: motor not connected, encoder not connected, or torque \
         too low ({counts} counts in {time_s:.2} s at {torque} N m)"
    )]
    DidNotMove {
        /// Which wheel.
        side: &'static str,
        /// Counts it moved.
        counts: i64,
        /// For how long it was driven \[s\].
        time_s: f64,
        /// At which torque \[N m\].
        torque: f32,
    },
    /// The wheel passed `--max-speed`: stopped.
    #[error("{side} wheel at {speed:.2} rad/s, above --max-speed {limit} rad/s: test stopped")]
    OverSpeed {
        /// Which wheel.
        side: &'static str,
        /// Its speed \[rad/s\].
        speed: f64,
        /// The limit \[rad/s\].
        limit: f64,
    },
    /// The board stopped the test itself: a latched fault, its time limit, a link-loss
    /// stop, or someone else disarmed it.
    #[error("the board stopped the {side} wheel's test: {state}, faults {faults}")]
    BoardStopped {
        /// Which wheel.
        side: &'static str,
        /// The state it reported.
        state: &'static str,
        /// The latched fault flags' names.
        faults: String,
    },
    /// `stop` was set (Ctrl-C).
    #[error("interrupted")]
    Interrupted,
}

/// Checks `o` against the board's own limits.
///
/// # Errors
/// [`CommissionError::Option`] naming the option.
pub fn check(o: &Options) -> Result<(), CommissionError> {
    let bad = |field, reason: String| Err(CommissionError::Option { field, reason });
    if !(o.torque.is_finite() && o.torque > 0.0 && o.torque <= OPEN_LOOP_TORQUE_MAX) {
        return bad(
            "--torque",
            format!(
                "{} N m not in (0, {OPEN_LOOP_TORQUE_MAX}] (the board's open-loop limit)",
                o.torque
            ),
        );
    }
    if !(o.time_s.is_finite() && o.time_s > 0.0 && o.time_s <= f64::from(OPEN_LOOP_MAX_S)) {
        return bad(
            "--time",
            format!(
                "{} s not in (0, {OPEN_LOOP_MAX_S}] (the board's open-loop limit)",
                o.time_s
            ),
        );
    }
    if !(o.max_speed.is_finite() && o.max_speed > 0.0) {
        return bad("--max-speed", format!("{} rad/s is not > 0", o.max_speed));
    }
    Ok(())
}
