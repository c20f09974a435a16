//! One wheel's open-loop test: from rest, a bounded torque on that wheel, its counts
//! logged from the telemetry, and what they say.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use ndo_smc_protocol::link::{
    DriveState, EncoderWire, LATCHING_MASK, MotorWire, ParamGroup, Params, Telemetry,
};

use super::{
    CommissionError, Options, REPEAT, REST_SPEED, SETTLE_S, WheelResult, back_emf_damping, fit,
    min_counts, side_name,
};
use crate::trace::fault_names;
use crate::{Client, HostError, Transport};

/// One logged telemetry sample of a test: time \[s\] and both wheels' raw counts
/// since the test started (unwrapped) \[counts\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Point {
    pub(super) t_s: f64,
    pub(super) count: f64,
    pub(super) other: f64,
}

/// One wheel's open-loop test; the drive disarmed at its end whatever happened.
pub(super) fn test_wheel<T: Transport>(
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
pub(super) fn settle<T: Transport>(
    client: &mut Client<T>,
    stop: &AtomicBool,
) -> Result<(), CommissionError> {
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
pub(super) fn judge(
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

pub(super) fn unexpected(what: &str, p: &Params) -> HostError {
    HostError::Unexpected {
        what: what.to_owned(),
        answer: format!("{p:?}"),
    }
}
