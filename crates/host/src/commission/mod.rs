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

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use ndo_smc_app::{OPEN_LOOP_MAX_S, OPEN_LOOP_TORQUE_MAX};
use ndo_smc_protocol::link::{
    DriveState, EncoderWire, LATCHING_MASK, MotorWire, ParamGroup, Params, Telemetry,
};

mod fit;

pub use fit::{Fit, back_emf_damping, fit};

use crate::trace::fault_names;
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
    fn indices(self) -> &'static [usize] {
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

/// One logged telemetry sample of a test: time \[s\] and both wheels' raw counts
/// since the test started (unwrapped) \[counts\].
#[derive(Clone, Copy, Debug, PartialEq)]
struct Point {
    t_s: f64,
    count: f64,
    other: f64,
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

/// One wheel's open-loop test; the drive disarmed at its end whatever happened.
fn test_wheel<T: Transport>(
    client: &mut Client<T>,
    options: &Options,
    i: usize,
    stop: &AtomicBool,
) -> Result<Vec<Point>, CommissionError> {
    let mut torque = [0.0; 2];
    torque[i] = options.torque;
    let outcome = drive_wheel(client, options, torque, i, stop);
    // A board that stopped the test itself has its bridges safe already, and a Disarm
    // would end a latched fault's state before anyone read it.
    if let Err(e @ CommissionError::BoardStopped { .. }) = outcome {
        return Err(e);
    }
    // The bridges back to their safe output in every other case (a link that failed may
    // not carry this: then the board's own command timeout stops the test).
    let disarmed = client.disarm();
    let points = outcome?;
    disarmed?;
    Ok(points)
}

fn drive_wheel<T: Transport>(
    client: &mut Client<T>,
    options: &Options,
    torque: [f32; 2],
    i: usize,
    stop: &AtomicBool,
) -> Result<Vec<Point>, CommissionError> {
    let side = side_name(i);
    let counts_per_rad = counts_per_rad(client)?;
    client.take_telemetry();
    let start = Instant::now();
    let mut next = start;
    let mut points: Vec<Point> = Vec::new();
    let mut last: Option<(u32, [u16; 2])> = None;
    let mut position = 0.0_f64;
    let mut other = 0.0_f64;
    let mut t_s = 0.0_f64;
    let mut seen_open_loop = false;
    while start.elapsed().as_secs_f64() < options.time_s {
        if stop.load(Ordering::SeqCst) {
            return Err(CommissionError::Interrupted);
        }
        match client.open_loop(torque) {
            // Refused once running: the board stopped the test between two samples.
            Err(HostError::Rejected { .. }) if seen_open_loop => {
                let t = client.next_telemetry(Duration::from_millis(500))?;
                return Err(stopped(side, &t));
            }
            other => other?,
        }
        for t in client.take_telemetry() {
            if t.state != DriveState::OpenLoop {
                if seen_open_loop || t.faults.0 & LATCHING_MASK != 0 {
                    return Err(stopped(side, &t));
                }
                // A sample from before the first request took effect.
                continue;
            }
            seen_open_loop = true;
            if let Some((t_us, counts)) = last {
                let dt = f64::from(t.t_us.wrapping_sub(t_us)) * 1e-6;
                let moved = f64::from(t.counts[i].wrapping_sub(counts[i]).cast_signed());
                let j = 1 - i;
                other += f64::from(t.counts[j].wrapping_sub(counts[j]).cast_signed());
                position += moved;
                t_s += dt;
                let speed = if dt > 0.0 {
                    (moved / counts_per_rad / dt).abs()
                } else {
                    0.0
                };
                if speed > options.max_speed {
                    return Err(CommissionError::OverSpeed {
                        side,
                        speed,
                        limit: options.max_speed,
                    });
                }
            }
            last = Some((t.t_us, t.counts));
            points.push(Point {
                t_s,
                count: position,
                other,
            });
        }
        next += REPEAT;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    Ok(points)
}

/// Waits until both wheels turn slower than [`REST_SPEED`] (from the counts of two
/// samples) or [`SETTLE_S`] passed, so that the next test starts from rest.
fn settle<T: Transport>(client: &mut Client<T>, stop: &AtomicBool) -> Result<(), CommissionError> {
    let per_rad = counts_per_rad(client)?;
    let start = Instant::now();
    let mut last: Option<Telemetry> = None;
    while start.elapsed().as_secs_f64() < SETTLE_S {
        if stop.load(Ordering::SeqCst) {
            return Err(CommissionError::Interrupted);
        }
        let t = client.next_telemetry(Duration::from_millis(500))?;
        if let Some(l) = last {
            let dt = f64::from(t.t_us.wrapping_sub(l.t_us)) * 1e-6;
            let still = (0..2).all(|i| {
                let moved = f64::from(t.counts[i].wrapping_sub(l.counts[i]).cast_signed());
                dt > 0.0 && (moved / per_rad / dt).abs() < REST_SPEED
            });
            if still {
                break;
            }
        }
        last = Some(t);
    }
    client.take_telemetry();
    Ok(())
}

fn stopped(side: &'static str, t: &Telemetry) -> CommissionError {
    let faults = fault_names(ndo_smc_protocol::link::FaultFlags(
        t.faults.0 & LATCHING_MASK,
    ));
    CommissionError::BoardStopped {
        side,
        state: crate::trace::state_name(t.state),
        faults: if faults.is_empty() {
            "none".to_owned()
        } else {
            faults
        },
    }
}

fn counts_per_rad<T: Transport>(client: &mut Client<T>) -> Result<f64, HostError> {
    match client.get(ParamGroup::Encoder)? {
        Params::Encoder(e) => Ok(f64::from(e.counts_per_rev) / std::f64::consts::TAU),
        other => Err(unexpected("get encoder", &other)),
    }
}

/// The verdict on one wheel's log: moved or not, which way, and the fit.
fn judge(
    points: &[Point],
    i: usize,
    encoder: &EncoderWire,
    motor: &MotorWire,
    options: &Options,
) -> Result<WheelResult, CommissionError> {
    let raw = points.last().map_or(0.0, |p| p.count);
    #[allow(clippy::cast_possible_truncation)] // a count change, well inside i64
    let raw_counts = raw.round() as i64;
    let min_counts = min_counts(encoder);
    let invert = encoder.invert.get(i).copied().unwrap_or(false);
    let forward_counts = if invert { -raw_counts } else { raw_counts };
    #[allow(clippy::cast_possible_truncation)] // a count change, well inside i64
    let dragged = points.last().map_or(0.0, |p| p.other).round() as i64;
    let other_invert = encoder.invert.get(1 - i).copied().unwrap_or(false);
    let dragged_counts = if other_invert { -dragged } else { dragged };
    if forward_counts.abs() < min_counts {
        return Err(CommissionError::DidNotMove {
            side: side_name(i),
            counts: forward_counts,
            time_s: points.last().map_or(0.0, |p| p.t_s),
            torque: options.torque,
        });
    }
    // The angle with the sign that makes it positive for positive torque [rad].
    let sign = forward_counts.signum() as f64 * if invert { -1.0 } else { 1.0 };
    let per_rad = f64::from(encoder.counts_per_rev) / std::f64::consts::TAU;
    let angle: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.t_s, sign * p.count / per_rad))
        .collect();
    let mut fit = fit(&angle, f64::from(options.torque));
    fit.viscous_friction = fit.damping - back_emf_damping(motor);
    Ok(WheelResult {
        index: i,
        forward_counts,
        flipped: forward_counts < 0,
        dragged_counts,
        fit,
    })
}

fn unexpected(what: &str, p: &Params) -> HostError {
    HostError::Unexpected {
        what: what.to_owned(),
        answer: format!("{p:?}"),
    }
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
