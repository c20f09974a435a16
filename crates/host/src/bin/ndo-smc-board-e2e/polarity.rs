//! Wheel polarity on the emulated board: `Arm` refused until confirmed, `commission`
//! finding a reversed wheel, and a wrong polarity confirmed by hand latching the
//! direction fault.

use std::thread;
use std::time::{Duration, Instant};

use ndo_smc_host::commission;
use ndo_smc_host::protocol::{DriveState, EncoderWire, FaultFlags, ParamGroup, Params, Rejection};
use ndo_smc_host::trace::fault_names;
use ndo_smc_host::{Client, HostError, TcpTransport};

use super::{Outcome, drive, telemetry};

/// First power-on with a wheel's encoder polarity set wrong: the board (told so without
/// a confirmation) refuses `Arm` with the reason; `commission` finds the reversed wheel,
/// flips its `encoder.invert` back and confirms; then `Arm` is accepted and the wheels
/// track.
pub fn commissioning(
    c: &mut Client<TcpTransport>,
    mut encoder: EncoderWire,
    o: &mut Outcome,
) -> Result<(), HostError> {
    rest_and_clear(c)?;
    let good = encoder.invert;
    encoder.invert[0] = !encoder.invert[0];
    c.set(Params::Encoder(encoder))?;
    let refused = c.arm();
    o.check(
        matches!(&refused, Err(HostError::Rejected { reason: Rejection::WrongState(r), .. })
            if r.contains("polarity not confirmed")),
        "an encoder.invert changed without confirmation: Arm refused with the reason",
        format!("{refused:?}"),
    );
    let options = commission::Options {
        time_s: 1.0,
        ..commission::Options::default()
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    let found = commission::commission(c, &options, &stop, |_| {});
    let Params::Encoder(after) = c.get(ParamGroup::Encoder)? else {
        return Err(HostError::Unexpected {
            what: "get encoder".to_owned(),
            answer: String::new(),
        });
    };
    o.check(
        matches!(&found, Ok(f) if f.wheels.len() == 2
            && f.wheels[0].flipped && !f.wheels[1].flipped
            && f.relative == commission::Relative::Agree)
            && after.invert == good
            && after.polarity_confirmed,
        "commission finds the reversed right wheel, flips its encoder.invert back, confirms",
        format!(
            "{:?}; encoder.invert {:?}, confirmed {}",
            found.as_ref().map(|f| (
                f.wheels
                    .iter()
                    .map(|w| (
                        w.forward_counts,
                        w.dragged_counts,
                        w.flipped,
                        w.fit.inertia,
                        w.fit.damping
                    ))
                    .collect::<Vec<_>>(),
                f.relative
            )),
            after.invert,
            after.polarity_confirmed
        ),
    );
    c.arm()?;
    let t = drive(c, [2.0, 2.0], 1.0)?;
    o.check(
        t.state == DriveState::Running && (t.w[0] - 2.0).abs() < 0.5 && (t.w[1] - 2.0).abs() < 0.5,
        "after commissioning, Arm is accepted and the wheels track 2 rad/s",
        format!(
            "{:?}, w {:?}, flags {}",
            t.state,
            t.w,
            fault_names(t.faults)
        ),
    );
    c.disarm()?;
    Ok(())
}

/// Sends `encoder` with `invert` and the polarity explicitly confirmed (the flag cleared
/// with the new invert, then set, as the board's rule asks): someone who confirmed a
/// wiring without testing it.
fn confirm(
    c: &mut Client<TcpTransport>,
    encoder: &mut EncoderWire,
    invert: [bool; 2],
) -> Result<(), HostError> {
    encoder.invert = invert;
    encoder.polarity_confirmed = false;
    c.set(Params::Encoder(*encoder))?;
    encoder.polarity_confirmed = true;
    c.set(Params::Encoder(*encoder))
}

/// The first-day mistake past the confirmation, a wheel's encoder polarity set wrong and
/// confirmed by hand (on the default encoder, set back at rest): the board latches the
/// direction fault early, its register says which and when, `Arm` is refused until a
/// clear, and with the polarity fixed (and confirmed) the drive runs again.
pub fn wrong_polarity(
    c: &mut Client<TcpTransport>,
    mut encoder: EncoderWire,
    o: &mut Outcome,
) -> Result<(), HostError> {
    // The link-loss stop of an earlier check is the register's first fault until a clear.
    rest_and_clear(c)?;
    let before = c.faults()?;
    let mut wrong = encoder.invert;
    wrong[0] = !wrong[0];
    confirm(c, &mut encoder, wrong)?;
    c.arm()?;
    let armed_us = telemetry(c)?.t_us;
    let armed = Instant::now();
    let mut faulted = None;
    while armed.elapsed() < Duration::from_secs(3) && faulted.is_none() {
        c.write([5.0, 4.0], [0.0, 0.0])?;
        thread::sleep(Duration::from_millis(10));
        faulted = c
            .read()?
            .map(|s| s.telemetry)
            .filter(|t| t.state == DriveState::Faulted);
    }
    let report = c.faults()?;
    let first = report.first;
    o.check(
        faulted.is_some_and(|t| t.faults.has(FaultFlags::DIRECTION_RIGHT) && t.w[0].abs() < 5.0)
            && first.is_some_and(|f| f.flag == FaultFlags::DIRECTION_RIGHT)
            && report.counts[6] == before.counts[6] + 1,
        "a wrong encoder polarity latches the direction fault (well below the over-speed limit)",
        format!(
            "{} ms of board time after arming; telemetry {:?}; register: first {first:?}, \
             counts {:?}, reset cause {}",
            first.map_or(0, |f| f.t_us.wrapping_sub(armed_us) / 1000),
            faulted.map(|t| (t.w, fault_names(t.faults))),
            report.counts,
            report.reset_cause.name()
        ),
    );
    let refused = c.arm();
    o.check(
        matches!(refused, Err(HostError::Rejected { .. })),
        "Arm is refused while the fault is latched",
        format!("{refused:?}"),
    );
    c.clear_faults()?;
    let mut fixed = encoder.invert;
    fixed[0] = !fixed[0];
    confirm(c, &mut encoder, fixed)?;
    c.arm()?;
    let t = drive(c, [2.0, 2.0], 0.5)?;
    let after = c.faults()?;
    o.check(
        t.state == DriveState::Running && after.first.is_none(),
        "after a clear and the polarity fixed, it arms and drives; the register keeps the count",
        format!("{:?}, w {:?}, counts {:?}", t.state, t.w, after.counts),
    );
    c.disarm()?;
    Ok(())
}

/// 300 ms for the wheels to come to rest (the telemetry read meanwhile), then the
/// latched faults cleared.
fn rest_and_clear(c: &mut Client<TcpTransport>) -> Result<(), HostError> {
    let rest = Instant::now();
    while rest.elapsed() < Duration::from_millis(300) {
        c.pump(Duration::from_millis(20))?;
    }
    c.clear_faults()
}
