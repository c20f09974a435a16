//! The pass/fail statistics on hand-made periods, and the injector's effect on a run.

use super::*;
use crate::scenario::{FaultKind, FaultSpec, FaultWheel};
use crate::sim::closed_loop::Period;
use crate::sim::law::{ControlOutput, Observation};
use crate::sim::trace::TraceRow;
use ndo_smc::Wheels;

const T: f64 = 0.01;

fn period(k: usize, dev: f64, torque: f32) -> Period {
    let mut out = ControlOutput::default();
    out.record.torque = Wheels::splat(torque);
    Period {
        obs: Observation {
            k,
            ..Observation::default()
        },
        out,
        row: TraceRow {
            x: dev,
            x_r: 0.0,
            torque: [f64::from(torque); 2],
            ..TraceRow::default()
        },
        ran: true,
        fault: ndo_smc::InputFault::NONE,
    }
}

fn judge(devs: &[f64]) -> RunStats {
    // Fault in periods 2 and 3, so it ends at k = 4.
    let timing = crate::scenario::FaultTiming {
        start_k: 2,
        end_k: 4,
        to_the_end: false,
    };
    let mut j = Judge::new(timing, T, 3.0);
    for (k, &d) in devs.iter().enumerate() {
        j.feed(&period(k, d, 1.0), 3.0);
    }
    j.finish()
}

#[test]
fn recovery_is_the_time_from_the_fault_end_to_the_last_period_over_the_limit() {
    // Over 5 mm in periods 2–5; the last over-limit period is 5, so the deviation is
    // under the limit for good from k = 6: (6 − 4)·T = 0.02 s.
    let s = judge(&[0.0, 0.0, 0.01, 0.01, 0.006, 0.006, 0.001, 0.001]);
    assert!((s.recovery_s.unwrap() - 0.02).abs() < 1e-12);
    assert!((s.peak_deviation_m - 0.01).abs() < 1e-12);
    assert!(s.passes(0.02) && !s.passes(0.019));
    // Over the limit only during the fault: recovered at once.
    assert_eq!(
        judge(&[0.0, 0.0, 0.01, 0.01, 0.001, 0.001]).recovery_s,
        Some(0.0)
    );
    // Over before the fault does not count for the peak (from the fault start on).
    assert!((judge(&[0.02, 0.0, 0.001, 0.0, 0.0]).peak_deviation_m - 0.001).abs() < 1e-12);
    // Still over at the end of the run: not recovered, fails whatever the limit.
    let s = judge(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.006]);
    assert_eq!(s.recovery_s, None);
    assert!(!s.passes(100.0));
    // Exactly at the limit counts as over (the criterion is "under 5 mm").
    assert!((judge(&[0.0, 0.0, 0.0, 0.0, 0.005, 0.0]).recovery_s.unwrap() - 0.01).abs() < 1e-12);
}

#[test]
fn torque_and_finiteness_fail_the_run() {
    let timing = crate::scenario::FaultTiming {
        start_k: 0,
        end_k: 1,
        to_the_end: false,
    };
    let mut j = Judge::new(timing, T, 3.0);
    j.feed(&period(0, 0.0, 3.5), 3.0);
    let s = j.finish();
    assert!(!s.torque_within_limits && s.all_finite && !s.passes(1.0));
    assert_eq!(s.clipped, 2);
    // Applied torque above a reduced actuator limit fails too.
    let mut j = Judge::new(timing, T, 3.0);
    j.feed(&period(0, 0.0, 2.0), 1.5);
    assert!(!j.finish().torque_within_limits);
    let mut j = Judge::new(timing, T, 3.0);
    j.feed(&period(0, 0.0, f32::NAN), 3.0);
    let s = j.finish();
    assert!(!s.all_finite && !s.torque_within_limits);
    let mut j = Judge::new(timing, T, 3.0);
    let mut p = period(0, 0.0, 1.0);
    p.row.d_hat[1] = f64::INFINITY;
    j.feed(&p, 3.0);
    assert!(!j.finish().all_finite);
}

fn case(
    kind: FaultKind,
    duration_s: Option<f64>,
    wheel: Option<FaultWheel>,
    magnitude: Option<f64>,
) -> FaultSpec {
    FaultSpec {
        name: kind.name().into(),
        kind,
        start_s: 0.005,
        duration_s,
        wheel,
        magnitude,
        recovery_s: 0.0,
        seed: None,
    }
}

/// The right wheel's reading frozen for the 3 periods from t = 5 ms.
fn frozen_right() -> FaultSpec {
    case(
        FaultKind::EncoderFreeze,
        Some(0.003),
        Some(FaultWheel::Right),
        None,
    )
}

/// Both wheels read zero for the 2 periods from t = 5 ms.
fn zeroed_both() -> FaultSpec {
    case(FaultKind::EncoderZero, Some(0.002), None, None)
}

#[test]
fn sensor_faults_rewrite_the_reading_in_their_periods_only() {
    use crate::sim::closed_loop::LoopHook;
    let read = |spec: FaultSpec| -> Vec<[f64; 2]> {
        let mut h = FaultInjector::new(&spec, 1e-3);
        (0..10)
            .map(|k| h.measurement(k, [k as f64, -(k as f64)]))
            .collect()
    };
    let frozen = read(frozen_right());
    assert_eq!(frozen[4], [4.0, -4.0]);
    assert_eq!(&frozen[5..8], &[[4.0, -5.0], [4.0, -6.0], [4.0, -7.0]]);
    assert_eq!(frozen[8], [8.0, -8.0]);
    let zero = read(zeroed_both());
    assert_eq!(
        &zero[4..8],
        &[[4.0, -4.0], [0.0, 0.0], [0.0, 0.0], [7.0, -7.0]]
    );
    let glitch = read(case(
        FaultKind::EncoderGlitch,
        None,
        Some(FaultWheel::Left),
        Some(100.0),
    ));
    assert_eq!(&glitch[4..7], &[[4.0, -4.0], [5.0, 95.0], [6.0, -6.0]]);
}

#[test]
fn on_an_encoder_the_sensor_faults_act_on_the_counter() {
    use crate::sim::closed_loop::LoopHook;
    // 2π·1000 counts per rev at 1 ms: one count per period is 1 rad/s.
    let cpr = Some((std::f64::consts::TAU * 1000.0).round() as u32);
    let read = |spec: FaultSpec| -> Vec<[u32; 2]> {
        let mut h = FaultInjector::new(&spec, 1e-3).on_encoder(cpr);
        // Right wheel 3 counts per period forward; left 2 backwards through the wrap.
        (0..10u32)
            .map(|k| h.counts(k as usize, [3 * k, 2u32.wrapping_sub(2 * k)]))
            .collect()
    };
    let frozen = read(frozen_right());
    // The reading froze at its rate: the counter goes on at 3 per period.
    assert_eq!(frozen[6], [18, 2u32.wrapping_sub(12)]);
    let zero = read(zeroed_both());
    assert_eq!(
        &zero[4..7],
        &[[12, 2u32.wrapping_sub(8)]; 3],
        "stopped at its last count"
    );
    assert_eq!(
        zero[7],
        [21, 2u32.wrapping_sub(14)],
        "running again after it"
    );
    let glitch = read(case(
        FaultKind::EncoderGlitch,
        None,
        Some(FaultWheel::Left),
        Some(100.0),
    ));
    assert_eq!(glitch[5], [15, 2u32.wrapping_sub(10).wrapping_add(100)]);
    assert_eq!(glitch[6], [18, 2u32.wrapping_sub(12)]);
    // Without an encoder the counter is left alone.
    let mut h = FaultInjector::new(&zeroed_both(), 1e-3);
    assert_eq!(h.counts(5, [7, 9]), [7, 9]);
}

#[test]
fn the_noise_ramp_grows_to_its_sigma_and_stays() {
    use crate::sim::closed_loop::LoopHook;
    let spec = FaultSpec {
        start_s: 1.0,
        ..case(FaultKind::NoiseRamp, Some(1.0), None, Some(0.02))
    };
    let mut h = FaultInjector::new(&spec, 1e-3);
    let noise: Vec<f64> = (0..4000).map(|k| h.measurement(k, [0.0, 0.0])[0]).collect();
    let rms = |s: &[f64]| (s.iter().map(|x| x * x).sum::<f64>() / s.len() as f64).sqrt();
    assert!(noise[..1000].iter().all(|&x| x == 0.0));
    // Linear ramp: the RMS over the ramp is σ/√3 = 0.01155; held at σ after it.
    assert!(
        (rms(&noise[1000..2000]) - 0.02 / 3f64.sqrt()).abs() < 0.0015,
        "{}",
        rms(&noise[1000..2000])
    );
    assert!(
        (rms(&noise[2000..4000]) - 0.02).abs() < 0.0015,
        "{}",
        rms(&noise[2000..4000])
    );
}

#[test]
fn plant_faults_are_set_at_onset_and_undone_at_the_end() {
    use crate::sim::closed_loop::LoopHook;
    let config = ndo_smc_plant::PlantConfig::default();
    let mut plant =
        ndo_smc_plant::Plant::new(&config, 1e-3, 10, ndo_smc_plant::RobotState::default()).unwrap();
    let traction = case(
        FaultKind::TractionLoss,
        Some(0.002),
        Some(FaultWheel::Left),
        Some(0.1),
    );
    let mut h = FaultInjector::new(&traction, 1e-3);
    let mut seen = Vec::new();
    for k in 0..9 {
        h.before_period(k, &mut plant);
        seen.push(plant.traction_scale());
    }
    assert_eq!(seen[4], [1.0, 1.0]);
    assert_eq!(&seen[5..8], &[[1.0, 0.1], [1.0, 0.1], [1.0, 1.0]]);
    let brownout = case(FaultKind::TorqueLimit, None, None, Some(0.5));
    let mut h = FaultInjector::new(&brownout, 1e-3);
    let limits: Vec<f64> = (0..9)
        .map(|k| {
            h.before_period(k, &mut plant);
            plant.torque_limit()
        })
        .collect();
    assert_eq!(limits, [3.0, 3.0, 3.0, 3.0, 3.0, 1.5, 1.5, 1.5, 1.5]);
    let payload = case(FaultKind::Payload, Some(0.001), None, Some(1.5));
    let mut h = FaultInjector::new(&payload, 1e-3);
    let factors: Vec<f64> = (0..8)
        .map(|k| {
            h.before_period(k, &mut plant);
            plant.robot().mass_factor
        })
        .collect();
    assert!((factors[5] - 1.65).abs() < 1e-12 && factors[4] == 1.1 && factors[6] == 1.1);
    let overrun = case(FaultKind::Overrun, None, None, None);
    let mut h = FaultInjector::new(&overrun, 1e-3);
    let runs: Vec<bool> = (0..8).map(|k| h.controller_runs(k)).collect();
    assert_eq!(runs, [true, true, true, true, true, false, true, true]);
}
