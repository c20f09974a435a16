//! The speed the drive runs on is the core's estimator's, from the counts and the
//! torque the wheels got: what the law reads, standstill on a flickering count, the
//! 16-bit wrap, the stale-encoder fault on the counts, a coarse encoder in closed loop.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used
)]

mod common;

use common::{Bench, Plant};
use ndo_smc::{
    EstimatorKind, I16F16, NominalModel, Scalar, SmcConfig, SmcState, SpeedEstimator, TorqueRange,
    VelocityInput,
};
use ndo_smc_app::{
    AppConfig, AppParams, AppState, Command, DriveOutput, Fault, Hardware, Mode, SafeOutput, Side,
    TickRecord, Wheels,
};

fn reference(w: f32) -> Option<Command> {
    Some(Command::Reference {
        w_ref: Wheels::splat(w),
        w_ref_dot: Wheels::splat(0.0),
    })
}

/// The default drive with an encoder of `counts_per_rev` read by `kind` at the bandwidth
/// the core recommends for that resolution (as `ndo-smc-sil board-params` writes it).
fn with_estimator(kind: EstimatorKind, counts_per_rev: u32) -> AppParams {
    let mut p = AppParams::default();
    p.encoder.estimator = kind;
    p.encoder.counts_per_rev = counts_per_rev;
    p.encoder.bandwidth =
        ndo_smc::EstimatorParams::recommended(counts_per_rev, p.period_s).bandwidth;
    p
}

/// An independent run of the core's estimator and law beside the drive, on the same
/// counts: the drive's speed, torque and observer state equal it bit for bit, and the
/// count sequence (a fractional count per period) is one where the estimate and the
/// count difference disagree, so a drive that read the difference would fail.
#[test]
fn the_law_reads_the_estimate_fed_the_torque_the_wheels_got() {
    let params = AppParams::default();
    let config = AppConfig::<f32>::new(&params).unwrap();
    let model = NominalModel::new(&params.robot).unwrap();
    let estimator =
        SpeedEstimator::<f32>::new(&model, &params.encoder.estimator_params(), 1.0e-3).unwrap();
    let law =
        SmcConfig::<f32>::new(&model, &params.gains, params.observer.as_ref(), 1.0e-3).unwrap();
    let mut hw = Bench::new();
    hw.counts = Wheels::new(100, 65_000);
    let mut state = AppState::new(&config, hw.counts, hw.now);
    // The left encoder is mirrored: forwards counts down.
    let forward = |c: Wheels<u16>| Wheels::new(c.right, c.left.wrapping_neg());
    let mut est_state = estimator.reset(forward(hw.counts));
    let mut applied = Wheels::splat(0.0f32);
    let mut law_state: Option<SmcState<f32>> = None;
    let mut largest_gap = 0.0f32;
    for k in 0..400 {
        // Right 2.5 counts per period on average, left 1⅓ (forwards).
        let d = Wheels::new(2 + (k % 2), -i32::from(k % 3 == 0));
        hw.advance(d, 1000);
        let command = if k == 0 {
            Some(Command::Arm)
        } else {
            reference(0.1)
        };
        let r = config.tick(&mut state, &mut hw, command);
        assert_eq!(r.mode, Mode::Running, "period {k}");
        let e = estimator.step(&mut est_state, forward(hw.counts), applied);
        assert_eq!(r.w, e.w, "period {k}: the drive's speed is the estimate");
        assert_eq!(state.speed(), e.w);
        let difference = e
            .counts_moved
            .map(|n| n as f32 * config.encoder().count_speed());
        largest_gap = largest_gap.max((difference.right - e.w.right).abs());

        let law_state = law_state.get_or_insert_with(|| SmcState::new(&law, e.w));
        let deliverable = e.w.map(|w| config.motor().deliverable(w));
        let available = TorqueRange {
            min: deliverable.map(|(lo, _)| lo),
            max: deliverable.map(|(_, hi)| hi),
        };
        let input = VelocityInput {
            w: e.w,
            w_ref: r.w_ref,
            w_ref_dot: r.w_ref_dot,
        };
        let step = law.step_within(law_state, &input, &available);
        assert_eq!(
            r.torque, step.torque,
            "period {k}: the law ran on the estimate"
        );
        assert_eq!(state.controller(), law_state, "period {k}");
        assert!(matches!(r.output, DriveOutput::Run(_)));
        applied = r.torque_applied;
    }
    // Half a count per period apart at the least: the two readings are distinguishable.
    assert!(
        largest_gap > 0.4 * config.encoder().count_speed(),
        "{largest_gap}"
    );
}

/// Peak-to-peak of the law's torque on each wheel over `records`.
fn torque_spread(records: &[TickRecord]) -> [f32; 2] {
    let spread = |f: fn(&TickRecord) -> f32| {
        let (lo, hi) = records
            .iter()
            .map(f)
            .fold((f32::MAX, f32::MIN), |(lo, hi), t| (lo.min(t), hi.max(t)));
        hi - lo
    };
    [spread(|r| r.torque.right), spread(|r| r.torque.left)]
}

/// Holding zero on a wheel that rests on an edge of a 1440-count encoder: the right
/// count flickers by one every period (4.4 rad/s as a difference). The count difference
/// puts that into the torque; the tracking estimators place the wheel on the edge and
/// the torque stays still.
#[test]
fn standstill_on_a_flickering_count_gives_no_torque_jitter() {
    fn run(kind: EstimatorKind) -> [f32; 2] {
        let mut params = with_estimator(kind, 1440);
        // The difference's torque jitter reaches the still left wheel through the
        // coupled model; its stale fault is not what this test is about.
        params.safety.stale_time_s = 10.0;
        let config = AppConfig::<f32>::new(&params).unwrap();
        let mut hw = Bench::new();
        let mut state = AppState::new(&config, hw.counts, hw.now);
        let mut tail = Vec::new();
        for k in 0..1500 {
            let flick = if k % 2 == 0 { 1 } else { -1 };
            hw.advance(Wheels::new(flick, 0), 1000);
            let command = if k == 0 {
                Some(Command::Arm)
            } else {
                reference(0.0)
            };
            let r = config.tick(&mut state, &mut hw, command);
            assert_eq!(r.mode, Mode::Running, "{kind:?} period {k}");
            if k >= 1000 {
                tail.push(r);
            }
        }
        torque_spread(&tail)
    }
    let difference = run(EstimatorKind::Difference);
    assert!(
        difference[0] > 1.0,
        "the difference jitters: {difference:?}"
    );
    for kind in [EstimatorKind::Observer, EstimatorKind::Pll] {
        let spread = run(kind);
        assert!(
            spread[0] < 1e-3 && spread[1] < 1e-3,
            "{kind:?}: torque peak-to-peak {spread:?} N m (difference {difference:?})"
        );
    }
}

/// 521 counts per period (20.0 rad/s on 163 840 counts per revolution) forwards, then
/// backwards: the 16-bit counter wraps every 126 periods, and the estimate stays on the
/// speed through every wrap, in f32 and in Q16.16. Disarmed and coasting, so that no
/// torque reaches the (motionless) bench.
#[test]
fn the_estimate_is_continuous_across_the_16_bit_wrap() {
    fn run<S: Scalar>() {
        let mut params = AppParams::default();
        params.safety.safe_output = SafeOutput::Coast;
        let config = AppConfig::<S>::new(&params).unwrap();
        let per_count = config.encoder().count_speed();
        let mut hw = Bench::new();
        hw.counts = Wheels::new(60_000, 5_000);
        let mut state = AppState::new(&config, hw.counts, hw.now);
        let mut wraps = 0;
        for (sign, periods) in [(1, 1000), (-1, 1000)] {
            for k in 0..periods {
                let before = hw.counts;
                hw.advance(Wheels::new(521 * sign, -521 * sign), 1000);
                let wrapped = (hw.counts.right < before.right) == (sign > 0);
                wraps += i32::from(wrapped);
                let r = config.tick(&mut state, &mut hw, None);
                assert_eq!(state.counts_moved(), Wheels::splat(521 * sign));
                if k >= 300 {
                    let w = 521.0 * sign as f32 * per_count;
                    for got in [r.w.right, r.w.left] {
                        assert!(
                            (got - w).abs() < 2e-3 * w.abs(),
                            "period {k} (wrapped: {wrapped}): {got} vs {w}"
                        );
                    }
                }
            }
        }
        assert!(wraps >= 14, "{wraps}");
    }
    run::<f32>();
    run::<I16F16>();
}

/// The law drives a wheel whose encoder never moves: the stale-encoder fault latches
/// after `stale_time_s` (50 periods) with every estimator (the count change, not the
/// estimate, is what it reads), and not while the count moves.
#[test]
fn the_stale_encoder_fault_latches_with_every_estimator() {
    for kind in [
        EstimatorKind::Observer,
        EstimatorKind::Pll,
        EstimatorKind::Difference,
    ] {
        let config = AppConfig::<f32>::new(&with_estimator(kind, 163_840)).unwrap();
        let mut hw = Bench::new();
        let mut state = AppState::new(&config, hw.counts, hw.now);
        hw.advance(Wheels::new(0, 0), 1000);
        config.tick(&mut state, &mut hw, Some(Command::Arm));
        // The left wheel creeps a count per period (under 10 % duty it would not count
        // as stale anyway), the right is frozen.
        let mut latched = None;
        for k in 1..=60 {
            hw.advance(Wheels::new(0, -1), 1000);
            let r = config.tick(&mut state, &mut hw, reference(10.0));
            if r.mode != Mode::Running {
                latched = Some((k, r.mode));
                break;
            }
        }
        let (k, mode) = latched.unwrap_or_else(|| panic!("{kind:?}: no fault in 60 periods"));
        assert_eq!(
            mode,
            Mode::Faulted(Fault::EncoderStale(Side::Right)),
            "{kind:?}"
        );
        // The first period ran at zero duty; 50 more under drive.
        assert!(
            (50..=52).contains(&k),
            "{kind:?}: latched after {k} periods"
        );
        assert_eq!(hw.output, Some(DriveOutput::Brake));
    }
}

/// The default robot with a 1440-count encoder on each wheel (a 360-line encoder on the
/// axle): arms, follows 10 rad/s and then −5 rad/s for 3 s each without a fault, in f32
/// and Q16.16. One count per period is 4.36 rad/s, so a speed read as the count
/// difference could not settle within 0.1 rad/s.
#[test]
fn a_1440_count_encoder_arms_and_runs_the_default_robot_without_over_speed() {
    fn run<S: Scalar>() {
        let (config, mut plant, mut state) = loaded_1440::<S>(EstimatorKind::Observer);
        for (w_ref, from) in [(10.0, 0), (-5.0, 3000)] {
            let mut tail = Vec::new();
            for k in from..from + 3000 {
                let r = running_period(&config, &mut state, &mut plant, k, w_ref);
                if k >= from + 2500 {
                    tail.push((plant.w, r.w));
                }
                plant.step();
            }
            for (true_w, estimate) in &tail {
                for i in 0..2 {
                    let est = [estimate.right, estimate.left][i];
                    assert!(
                        (true_w[i] - f64::from(w_ref)).abs() < 0.1,
                        "{} → {true_w:?}",
                        w_ref
                    );
                    assert!(
                        (f64::from(est) - true_w[i]).abs() < 0.1,
                        "{est} vs {true_w:?}"
                    );
                }
            }
        }
    }
    run::<f32>();
    run::<I16F16>();
}

/// Edge timing on the same 1440-count encoder, the edges captured by the clock: the drive
/// reads the speed between captured edges and follows 10 rad/s and then −5 rad/s within
/// 0.05 rad/s (the count difference is in steps of 4.36 rad/s), in f32 and Q16.16.
#[test]
fn edge_timing_reads_the_speed_between_captured_edges() {
    fn run<S: Scalar>() {
        let (config, mut plant, mut state) = loaded_1440::<S>(EstimatorKind::EdgeTiming);
        for (w_ref, from) in [(10.0, 0), (-5.0, 3000)] {
            let mut worst = 0.0f64;
            for k in from..from + 3000 {
                let r = running_period(&config, &mut state, &mut plant, k, w_ref);
                if k >= from + 2500 {
                    let est = [r.w.right, r.w.left];
                    for i in 0..2 {
                        worst = worst.max((f64::from(est[i]) - plant.w[i]).abs());
                    }
                }
                plant.step();
            }
            assert!(worst < 0.05, "{w_ref} rad/s: worst error {worst} rad/s");
        }
    }
    run::<f32>();
    run::<I16F16>();
}

/// The default robot under a load of (0.3, 0.2) N m, a 1440-count encoder on each wheel and
/// `kind`'s speed estimator: its app, plant and state.
fn loaded_1440<S: Scalar>(kind: EstimatorKind) -> (AppConfig<S>, Plant, AppState<S>) {
    let params = with_estimator(kind, 1440);
    let config = AppConfig::<S>::new(&params).unwrap();
    let mut plant = Plant::new(&params.robot, 1.0, &params.motor, 1440, 1000);
    plant.load = [0.3, 0.2];
    let state = AppState::new(&config, plant.read_encoders(), plant.now_us());
    (config, plant, state)
}

/// Period `k` of a run from rest: `Arm` at 0, then the reference `w_ref` [rad/s]; the
/// drive must still be running after it.
fn running_period<S: Scalar>(
    config: &AppConfig<S>,
    state: &mut AppState<S>,
    plant: &mut Plant,
    k: usize,
    w_ref: f32,
) -> TickRecord {
    let command = if k == 0 {
        Some(Command::Arm)
    } else {
        reference(w_ref)
    };
    let r = config.tick(state, plant, command);
    assert_eq!(r.mode, Mode::Running, "period {k}: {r:?}");
    r
}
