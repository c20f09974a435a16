//! The board's fault register as text a user can act on.

use std::fmt::Write as _;

use ndo_smc_protocol::link::{FaultFlags, FaultReport, LATCHING};

/// What a fault bit means and what to look at.
pub fn describe(bit: u16) -> &'static str {
    match bit {
        FaultFlags::OVER_SPEED_RIGHT | FaultFlags::OVER_SPEED_LEFT => {
            "the wheel turned faster than safety.over_speed: a runaway (a motor lead or \
             encoder channel swapped: check motor.invert and encoder.invert) or an encoder \
             counting noise"
        }
        FaultFlags::ENCODER_STALE_RIGHT | FaultFlags::ENCODER_STALE_LEFT => {
            "the count did not change for safety.stale_time_s at a duty above \
             safety.stale_duty: the encoder is disconnected or the wheel is blocked"
        }
        FaultFlags::DIRECTION_RIGHT | FaultFlags::DIRECTION_LEFT => {
            "the wheel sped up against its torque: a motor lead or encoder channel is swapped, \
             or motor.invert / encoder.invert is wrong (the loop pushed the wheel away from \
             its reference)"
        }
        FaultFlags::TIMING => {
            "the control period was off by more than safety.period_tolerance: a mis-set timer \
             or a starved control interrupt"
        }
        FaultFlags::LINK_LOST => {
            "no reference for safety.command_timeout_s: the drive ramped to zero and stopped \
             (arm again to drive)"
        }
        FaultFlags::WATCHDOG_RESET => "the last reset was the watchdog's: the control loop hung",
        FaultFlags::CRYSTAL_FAILED => {
            "the crystal did not start (or started but gave no signal to measure): running \
             from the internal oscillator (timing within its ±1 % only; check the crystal and \
             NDO_SMC_HSE_HZ)"
        }
        FaultFlags::CRYSTAL_OFF_FREQUENCY => {
            "the crystal runs, but measured against the internal oscillator it was more than \
             2 % (plus that oscillator's 1 %) off NDO_SMC_HSE_HZ: another crystal than the \
             image was built for, so the board runs from the internal oscillator (rebuild with \
             the fitted crystal's NDO_SMC_HSE_HZ; the defmt log says the measured frequency)"
        }
        FaultFlags::DEFAULT_PARAMS => {
            "the parameter store was blank, corrupt or rejected: the defaults are in use"
        }
        _ => "unknown flag",
    }
}

/// The register, one line per latched flag with what it means, then the first fault,
/// the counts and the reset cause.
pub fn report_text(r: &FaultReport) -> String {
    let mut out = String::new();
    let set: Vec<_> = FaultFlags::NAMES
        .iter()
        .filter(|(bit, _)| r.latched.has(*bit))
        .collect();
    if set.is_empty() {
        out.push_str("latched    none\n");
    }
    for (bit, name) in set {
        let _ = writeln!(out, "latched    {name}: {}", describe(*bit));
    }
    match r.first {
        Some(f) => {
            let name = name_of(f.flag);
            let _ = writeln!(
                out,
                "first      {name} at t {:.3} s (board clock, since the last clear)",
                f64::from(f.t_us) * 1e-6
            );
        }
        None => out.push_str("first      none since the last clear\n"),
    }
    let counts: Vec<String> = LATCHING
        .iter()
        .zip(r.counts)
        .filter(|(_, n)| *n > 0)
        .map(|(bit, n)| format!("{} {n}", name_of(*bit)))
        .collect();
    let _ = writeln!(
        out,
        "since boot {}",
        if counts.is_empty() {
            "no fault".to_owned()
        } else {
            counts.join(", ")
        }
    );
    let _ = writeln!(out, "reset      {}", r.reset_cause.name());
    out
}

fn name_of(bit: u16) -> &'static str {
    FaultFlags::NAMES
        .iter()
        .find(|(b, _)| *b == bit)
        .map_or("unknown", |(_, n)| n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_protocol::link::{FirstFault, ResetCause};

    #[test]
    fn every_flag_has_its_own_text_and_the_report_names_first_counts_and_reset() {
        let mut texts: Vec<_> = FaultFlags::NAMES
            .iter()
            .map(|(b, _)| describe(*b))
            .collect();
        assert!(texts.iter().all(|t| *t != "unknown flag"));
        texts.dedup();
        assert_eq!(
            texts.len(),
            FaultFlags::NAMES.len() - 3,
            "right/left share a text"
        );
        let r = FaultReport {
            latched: FaultFlags(FaultFlags::OVER_SPEED_LEFT | FaultFlags::DEFAULT_PARAMS),
            first: Some(FirstFault {
                flag: FaultFlags::OVER_SPEED_LEFT,
                t_us: 1_250_000,
            }),
            counts: [0, 2, 0, 0, 0, 1, 0, 0],
            reset_cause: ResetCause::IndependentWatchdog,
        };
        let text = report_text(&r);
        assert!(
            text.contains("latched    over_speed_left: the wheel turned faster"),
            "{text}"
        );
        assert!(text.contains("latched    default_params"), "{text}");
        assert!(
            text.contains("first      over_speed_left at t 1.250 s"),
            "{text}"
        );
        assert!(
            text.contains("since boot over_speed_left 2, link_lost 1"),
            "{text}"
        );
        assert!(text.contains("reset      watchdog"), "{text}");
    }
}
