//! Commissioning a board: which way each wheel counts under a positive torque, found
//! by a bounded open-loop test, fixed in `encoder.invert` and marked confirmed, so that
//! closed-loop `Arm` is accepted (`ndo-smc-ctl commission`, `docs/board.md`).
//!
//! One wheel at a time, the board is asked for a small open-loop torque on that wheel
//! (`Request::OpenLoop`, repeated every [`REPEAT`]; the other wheel gets zero duty, which
//! brakes it) for [`Options::time_s`], and its raw encoder counts are logged from the
//! telemetry. The test stops — the drive disarmed, the bridges in their safe output —
//! at the end of its time, when the wheel passes [`Options::max_speed`], when the board
//! latches a fault or stops on its own, when the link fails, or when `stop` is set
//! (Ctrl-C). Afterwards:
//!
//! - a wheel that moved less than [`MIN_TURN_REV`] of a revolution did not move: the
//!   motor or the encoder is not connected, or the torque is too low;
//! - the sign of its count change in the board's forward sense (raw counts, negated
//!   where `encoder.invert`) says whether positive torque turns it forwards as the loop
//!   sees it; where it does not, `encoder.invert` is flipped. The board cannot tell a
//!   swapped motor lead from a swapped encoder channel (both reverse the count for a
//!   positive torque), and for the loop the two fixes are the same; the encoder is the
//!   one flipped because it leaves the bridges' sense, and so what a positive duty does
//!   to the real wheel, as it was wired;
//! - with both wheels tested, the other wheel's counts (dragged along through the
//!   robot's body) say whether the two motors move the robot the same way
//!   ([`Relative`]); where they do not, the left wheel's `motor.invert` and
//!   `encoder.invert` are both flipped, which keeps its loop sign and makes a straight
//!   reference drive straight. Whether positive is *forwards* for the robot no count can
//!   tell: if a positive reference then drives the robot backwards, flip both inverts of
//!   both wheels and commission again;
//! - the wheel's inertia and damping, roughly ([`fit`]).
//!
//! Then the inverts are written with `encoder.polarity_confirmed` set (a changed
//! `motor.invert` first, then the new `encoder.invert` with the flag cleared, then the flag
//! set, as the board's rule asks) and saved, unless told not to. Every test starts from
//! rest (both wheels below [`REST_SPEED`], or after [`SETTLE_S`]). With one wheel tested, the
//! flag is set only if it was set before (the other wheel was confirmed then).

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use ndo_smc_protocol::link::{EncoderWire, MotorWire, ParamGroup, Params};

mod fit;
mod options;
mod wheel;

use wheel::{judge, settle, test_wheel, unexpected};

pub use fit::{Fit, back_emf_damping, fit};
pub use options::{CommissionError, Options, Wheel, check, side_name};

use crate::{Client, HostError, Transport};

/// How often the open-loop request is repeated: well inside the board's default 100 ms
/// command timeout, after which it stops the test itself.
pub const REPEAT: Duration = Duration::from_millis(20);
/// Least turn that counts as moving \[rev\]: 1/100 of a revolution, far above encoder
/// noise (a flickering count) and a wheel settling in its gearbox backlash.
pub const MIN_TURN_REV: f64 = 0.01;
/// Least count change that counts as moving, for encoders so coarse that
/// [`MIN_TURN_REV`] is fewer counts \[counts\].
pub const MIN_TURN_COUNTS: i64 = 4;
/// How long the host waits at most for the wheels to come to rest before a test \[s\].
pub const SETTLE_S: f64 = 3.0;
/// Wheel speed below which a wheel counts as at rest \[rad/s\].
pub const REST_SPEED: f64 = 0.02;

/// What one wheel's test found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelResult {
    /// 0 right, 1 left.
    pub index: usize,
    /// Count change in the board's forward sense with the `encoder.invert` it had
    /// \[counts\].
    pub forward_counts: i64,
    /// `encoder.invert` flipped for this wheel.
    pub flipped: bool,
    /// Count change of the other wheel, dragged along through the robot's body, in its
    /// forward sense with the `encoder.invert` it had \[counts\].
    pub dragged_counts: i64,
    /// The fit of the response.
    pub fit: Fit,
}

/// The whole run's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Each tested wheel.
    pub wheels: Vec<WheelResult>,
    /// `encoder.invert` as written.
    pub encoder_invert: [bool; 2],
    /// `motor.invert` as written.
    pub motor_invert: [bool; 2],
    /// Whether the two wheels turn the robot the same way for positive torque.
    pub relative: Relative,
    /// `encoder.polarity_confirmed` as written.
    pub confirmed: bool,
    /// The store's generation, if saved.
    pub saved: Option<u32>,
}

/// What the dragged wheels said about the two motors' senses (both wheels tested).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relative {
    /// Positive torque on either wheel moves the robot the same way.
    Agree,
    /// They moved it opposite ways (one motor's lead and encoder both swapped against
    /// the other's, so a straight reference would spin the robot): the left wheel's
    /// `motor.invert` and `encoder.invert` were both flipped, which keeps its loop sign.
    /// Which of the two wheels is the one that is wrong the counts cannot tell; if the
    /// robot now drives backwards, flip both wheels' pairs.
    Opposite,
    /// Not checked: one wheel tested, or the other wheel was not dragged along far
    /// enough (a robot on blocks), or the two tests disagreed.
    Unknown,
}

/// Runs the commissioning on the board behind `client` (disarmed, no fault latched):
/// the tests, the new `encoder.invert`, the confirmation and the save. Prints nothing;
/// `progress` is told each wheel's result as it comes.
///
/// # Errors
/// [`CommissionError`]: options, link, a wheel that did not move, over speed, the
/// board stopping, `stop`. The board is disarmed whenever a test was started, and its
/// parameters are unchanged unless every test passed.
pub fn commission<T: Transport>(
    client: &mut Client<T>,
    options: &Options,
    stop: &AtomicBool,
    mut progress: impl FnMut(&WheelResult),
) -> Result<Outcome, CommissionError> {
    check(options)?;
    let recording = client.recording();
    client.record(true);
    let outcome = run(client, options, stop, &mut progress);
    client.record(recording);
    outcome
}

fn run<T: Transport>(
    client: &mut Client<T>,
    options: &Options,
    stop: &AtomicBool,
    progress: &mut impl FnMut(&WheelResult),
) -> Result<Outcome, CommissionError> {
    let encoder = match client.get(ParamGroup::Encoder)? {
        Params::Encoder(e) => e,
        other => return Err(unexpected("get encoder", &other).into()),
    };
    let motor = match client.get(ParamGroup::Motor)? {
        Params::Motor(m) => m,
        other => return Err(unexpected("get motor", &other).into()),
    };
    let mut results = Vec::new();
    for &i in options.wheels.indices() {
        // From rest: a wheel still turning from an earlier run (or the last test) would
        // read as dragged the wrong way.
        settle(client, stop)?;
        let points = test_wheel(client, options, i, stop)?;
        let result = judge(&points, i, &encoder, &motor, options)?;
        progress(&result);
        results.push(result);
    }
    let mut invert = encoder.invert;
    for r in &results {
        if r.flipped {
            invert[r.index] = !invert[r.index];
        }
    }
    let relative = relative(&results, min_counts(&encoder));
    let mut motor_invert = motor.invert;
    if relative == Relative::Opposite {
        motor_invert[1] = !motor_invert[1];
        invert[1] = !invert[1];
    }
    let confirmed = options.wheels == Wheel::Both || encoder.polarity_confirmed;
    write_polarity(client, &encoder, &motor, invert, motor_invert, confirmed)?;
    let saved = if options.save {
        Some(client.save()?)
    } else {
        None
    };
    Ok(Outcome {
        wheels: results,
        encoder_invert: invert,
        motor_invert,
        relative,
        confirmed,
        saved,
    })
}

/// From both wheels' tests: the sign of the motors' agreement, m_R·m_L, is the right
/// wheel's own count sign times the right encoder's count sign while the left wheel was
/// driven (s_R·d_L = m_R·e_R·m_L·e_R), and the same from the other test (s_L·d_R); it is
/// used only when each wheel dragged the other by at least a quarter of `min` counts
/// (on the default robot the braked wheel follows by about a third of the driven one's
/// turn) and both say the same.
fn relative(results: &[WheelResult], min: i64) -> Relative {
    let [r, l] = results else {
        return Relative::Unknown;
    };
    let min = (min / 4).max(MIN_TURN_COUNTS);
    if r.dragged_counts.abs() < min || l.dragged_counts.abs() < min {
        return Relative::Unknown;
    }
    let a = r.forward_counts.signum() * l.dragged_counts.signum();
    let b = l.forward_counts.signum() * r.dragged_counts.signum();
    match (a, b) {
        (1, 1) => Relative::Agree,
        (-1, -1) => Relative::Opposite,
        _ => Relative::Unknown,
    }
}

/// Least count change that counts as moving on `encoder` \[counts\].
fn min_counts(encoder: &EncoderWire) -> i64 {
    #[allow(clippy::cast_possible_truncation)] // ≤ 2³² / 100
    let turn = (MIN_TURN_REV * f64::from(encoder.counts_per_rev)).round() as i64;
    turn.max(MIN_TURN_COUNTS)
}

/// Writes the polarity as the board's rule wants it: a changed `motor.invert` first
/// (which clears the flag), a changed `encoder.invert` with the flag cleared, then the
/// flag set on its own.
fn write_polarity<T: Transport>(
    client: &mut Client<T>,
    encoder: &EncoderWire,
    motor: &MotorWire,
    invert: [bool; 2],
    motor_invert: [bool; 2],
    confirmed: bool,
) -> Result<(), HostError> {
    let with = |invert, polarity_confirmed| {
        Params::Encoder(EncoderWire {
            invert,
            polarity_confirmed,
            ..*encoder
        })
    };
    let rewired = invert != encoder.invert || motor_invert != motor.invert;
    if motor_invert != motor.invert {
        client.set(Params::Motor(MotorWire {
            invert: motor_invert,
            ..*motor
        }))?;
    }
    if rewired {
        client.set(with(invert, false))?;
    }
    if rewired || confirmed != encoder.polarity_confirmed {
        client.set(with(invert, confirmed))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_beyond_the_board_s_limits_are_named() {
        let field = |o: Options| match check(&o) {
            Err(CommissionError::Option { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let d = Options::default();
        assert!(check(&d).is_ok());
        assert_eq!(field(Options { torque: 0.0, ..d }), "--torque");
        assert_eq!(
            field(Options {
                torque: f32::NAN,
                ..d
            }),
            "--torque"
        );
        assert_eq!(field(Options { time_s: 6.0, ..d }), "--time");
        assert_eq!(
            field(Options {
                max_speed: -1.0,
                ..d
            }),
            "--max-speed"
        );
    }
}
