//! Arming, the safe state, over-speed, stale-encoder and timing latches, command
//! rejection.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used
)]

mod common;

use common::{Bench, STILL, TICK_US, setup, tick};
use ndo_smc_app::{
    AppConfig, AppParams, AppState, Command, DriveOutput, Fault, Mode, Refusal, SafeOutput,
    SafetyParams, Side, Wheels,
};

fn reference(w: f32) -> Command {
    Command::Reference {
        w_ref: Wheels::splat(w),
        w_ref_dot: Wheels::splat(0.0),
    }
}

#[test]
fn starts_disarmed_in_the_safe_state_and_arms_and_disarms() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    let r = tick(&config, &mut state, &mut hw, STILL, None);
    assert_eq!(r.mode, Mode::Disarmed);
    assert_eq!(hw.output, Some(DriveOutput::Brake));
    let r = tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    assert_eq!(r.mode, Mode::Running);
    assert!(matches!(hw.output, Some(DriveOutput::Run(_))));
    let r = tick(&config, &mut state, &mut hw, STILL, Some(Command::Disarm));
    assert_eq!(r.mode, Mode::Disarmed);
    assert_eq!(hw.output, Some(DriveOutput::Brake));
    assert_eq!(hw.writes, 3, "exactly one write per tick");
}

#[test]
fn coast_can_be_the_safe_state() {
    let mut p = AppParams::default();
    p.safety.safe_output = SafeOutput::Coast;
    let (config, mut state, mut hw) = setup(&p);
    tick(&config, &mut state, &mut hw, STILL, None);
    assert_eq!(hw.output, Some(DriveOutput::Coast));
}

#[test]
fn references_are_ignored_unless_running_or_if_not_finite() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(5.0)));
    assert_eq!(r.w_ref, Wheels::splat(0.0));
    assert_eq!(state.rejected_commands(), 1);
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    // The reference sent while disarmed did not survive the arm.
    let r = tick(&config, &mut state, &mut hw, STILL, None);
    assert_eq!(r.w_ref, Wheels::splat(0.0));
    let nan = Command::Reference {
        w_ref: Wheels::new(1.0, f32::NAN),
        w_ref_dot: Wheels::splat(0.0),
    };
    let r = tick(&config, &mut state, &mut hw, STILL, Some(nan));
    assert_eq!(r.w_ref, Wheels::splat(0.0));
    assert_eq!(state.rejected_commands(), 2);
    let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(5.0)));
    assert_eq!(r.w_ref, Wheels::splat(5.0));
    // Clamped to safety.reference_limit = 25 rad/s.
    let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(100.0)));
    assert_eq!(r.w_ref, Wheels::splat(25.0));
}

/// 40 rad/s at 0.0383495 rad/s per count is 1043.0 counts per tick. The limit applies
/// to the estimate, which a wheel reaches by accelerating (here over 0.5 s), and to a
/// count change of twice that (2086 counts) in a single period, however sudden (a
/// reference every period keeps the command timeout away). Both
/// wheels turn (a frozen one under drive would latch the stale fault); the right, a
/// count faster, trips first.
#[test]
fn over_speed_latches_until_rearmed_at_a_safe_speed() {
    const HOLD: Option<Command> = Some(Command::Reference {
        w_ref: Wheels::new(0.0, 0.0),
        w_ref_dot: Wheels::new(0.0, 0.0),
    });
    // The wheels are driven from outside against a zero reference, so the law brakes at
    // its limit while they speed up: the direction check would latch first. Its time
    // (the stale time) is set beyond this test's 0.8 s of forcing.
    let mut params = AppParams::default();
    params.safety.stale_time_s = 1.0;
    let (config, mut state, mut hw) = setup(&params);
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    for k in 1..=500 {
        let r = tick(
            &config,
            &mut state,
            &mut hw,
            Wheels::new(k * 1040 / 500, -k * 1039 / 500),
            HOLD,
        );
        assert_eq!(r.mode, Mode::Running, "period {k}: {:?}", r.w);
    }
    for _ in 0..200 {
        let r = tick(&config, &mut state, &mut hw, Wheels::new(1040, -1039), HOLD);
        assert_eq!(r.mode, Mode::Running, "39.9 rad/s is allowed: {:?}", r.w);
    }
    let r = tick(&config, &mut state, &mut hw, Wheels::new(1040, -1039), HOLD);
    assert!(
        (r.w.right - 1040.0 * 0.038_349_52).abs() < 1e-3,
        "{:?}",
        r.w
    );
    // 40.1 rad/s: the estimate crosses the limit within its settling time.
    let tripped = (0..100).find_map(|_| {
        let r = tick(&config, &mut state, &mut hw, Wheels::new(1046, -1045), HOLD);
        (r.mode != Mode::Running).then_some(r)
    });
    let r = tripped.unwrap_or_else(|| panic!("no over-speed at 40.1 rad/s"));
    assert_eq!(r.mode, Mode::Faulted(Fault::OverSpeed(Side::Right)));
    assert!(r.w.right > 40.0, "{:?}", r.w);
    assert_eq!(hw.output, Some(DriveOutput::Brake));
    // Latched: slowing down does not clear it, references are ignored.
    let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(1.0)));
    assert_eq!(r.mode, Mode::Faulted(Fault::OverSpeed(Side::Right)));
    assert_eq!(hw.output, Some(DriveOutput::Brake));
    for _ in 0..500 {
        tick(&config, &mut state, &mut hw, STILL, None);
    }
    // Arming does not clear it: only its own command does.
    let r = tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    assert_eq!(r.mode, Mode::Faulted(Fault::OverSpeed(Side::Right)));
    assert_eq!(
        config.command(&mut state, Command::Arm),
        Err(Refusal::FaultLatched(Fault::OverSpeed(Side::Right)))
    );
    let r = tick(
        &config,
        &mut state,
        &mut hw,
        STILL,
        Some(Command::ClearFaults),
    );
    assert_eq!(r.mode, Mode::Disarmed);
    // Arming while a wheel (here the left, backwards) is over speed is refused: a
    // jump of 2100 counts in one period trips on the count change alone.
    let r = tick(
        &config,
        &mut state,
        &mut hw,
        Wheels::new(0, 2100),
        Some(Command::Arm),
    );
    assert!(
        r.w.left.abs() < 40.0,
        "the estimate lags the jump: {:?}",
        r.w
    );
    assert_eq!(r.mode, Mode::Faulted(Fault::OverSpeed(Side::Left)));
    assert_eq!(hw.output, Some(DriveOutput::Brake));
    // …and accepted once both are below the limit (the estimate has settled).
    for _ in 0..500 {
        tick(&config, &mut state, &mut hw, Wheels::new(5, -5), None);
    }
    tick(
        &config,
        &mut state,
        &mut hw,
        Wheels::new(5, -5),
        Some(Command::ClearFaults),
    );
    let r = tick(
        &config,
        &mut state,
        &mut hw,
        Wheels::new(5, -5),
        Some(Command::Arm),
    );
    assert_eq!(r.mode, Mode::Running);
    assert!(matches!(hw.output, Some(DriveOutput::Run(_))));
}

/// Reference 10 rad/s from rest: the law asks for its 3 N m limit, i.e. 3 V = 12.5 %
/// duty ≥ stale_duty = 10 %, while the encoders stay frozen. stale_time 50 ms at 1 kHz
/// is 50 periods.
#[test]
fn a_frozen_encoder_under_drive_latches_after_the_stale_time() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    // First driving tick: the previous period was driven at duty 0, so it does not count.
    let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(10.0)));
    assert!((r.duty.right - 0.125).abs() < 1e-6, "{r:?}");
    for k in 1..50 {
        let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(10.0)));
        assert_eq!(r.mode, Mode::Running, "tripped early, at period {k}");
    }
    let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(10.0)));
    assert_eq!(r.mode, Mode::Faulted(Fault::EncoderStale(Side::Right)));
    assert_eq!(hw.output, Some(DriveOutput::Brake));
    // Latched even when the counts move again.
    let r = tick(&config, &mut state, &mut hw, Wheels::new(3, 3), None);
    assert_eq!(r.mode, Mode::Faulted(Fault::EncoderStale(Side::Right)));
    let r = tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    assert_eq!(r.mode, Mode::Faulted(Fault::EncoderStale(Side::Right)));
    let r = clear_and_arm(&config, &mut state, &mut hw);
    assert_eq!(r.mode, Mode::Running);
}

#[test]
fn a_moving_encoder_or_a_low_duty_never_counts_as_stale() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    // A count every 40 ms at full drive: the counter restarts before reaching 50.
    for k in 0..400 {
        let d = if k % 40 == 0 {
            Wheels::new(1, 1)
        } else {
            STILL
        };
        let r = tick(&config, &mut state, &mut hw, d, Some(reference(10.0)));
        assert_eq!(r.mode, Mode::Running, "period {k}");
    }
    // Frozen, but holding zero speed needs no duty.
    let (config, mut state, mut hw) = setup(&AppParams::default());
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    for _ in 0..400 {
        let r = tick(&config, &mut state, &mut hw, STILL, Some(reference(0.0)));
        assert_eq!(r.mode, Mode::Running);
    }
}

#[test]
fn only_the_frozen_wheel_is_reported() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    let mut last = None;
    for _ in 0..60 {
        let r = tick(
            &config,
            &mut state,
            &mut hw,
            Wheels::new(1, 0),
            Some(reference(10.0)),
        );
        last = Some(r.mode);
    }
    assert_eq!(last, Some(Mode::Faulted(Fault::EncoderStale(Side::Left))));
}

#[test]
fn stale_time_is_counted_in_periods_of_the_configured_rate() {
    // 10 kHz: 50 ms is 500 periods.
    let p = AppParams {
        period_s: 1.0e-4,
        safety: SafetyParams {
            stale_time_s: 0.05,
            ..SafetyParams::default()
        },
        ..AppParams::default()
    };
    let config = AppConfig::<f32>::new(&p).unwrap();
    let mut hw = Bench::new();
    let mut state = AppState::new(&config, hw.counts, hw.now);
    let mut step = |cmd| {
        hw.advance(STILL, 100);
        config.tick(&mut state, &mut hw, cmd)
    };
    step(Some(Command::Arm));
    step(Some(reference(10.0)));
    for k in 1..500 {
        assert_eq!(
            step(Some(reference(10.0))).mode,
            Mode::Running,
            "period {k}"
        );
    }
    assert_eq!(
        step(Some(reference(10.0))).mode,
        Mode::Faulted(Fault::EncoderStale(Side::Right))
    );
}

#[test]
fn several_commands_in_one_period_apply_in_order() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    hw.advance(STILL, TICK_US);
    let r = config.tick(
        &mut state,
        &mut hw,
        [Command::Arm, reference(2.0), reference(3.0)],
    );
    assert_eq!(r.mode, Mode::Running);
    assert_eq!(r.w_ref, Wheels::splat(3.0), "the last reference wins");
    hw.advance(STILL, TICK_US);
    let r = config.tick(&mut state, &mut hw, [reference(1.0), Command::Disarm]);
    assert_eq!(r.mode, Mode::Disarmed);
    hw.advance(STILL, TICK_US);
    let r = config.tick(&mut state, &mut hw, core::iter::empty());
    assert_eq!(r.mode, Mode::Disarmed);
}

/// One tick `us` after the previous one, wheels and reference at rest (no stale trip).
fn tick_after(
    config: &AppConfig<f32>,
    state: &mut AppState<f32>,
    hw: &mut Bench,
    us: u32,
) -> ndo_smc_app::TickRecord {
    hw.advance(STILL, us);
    config.tick(state, hw, Some(reference(0.0)))
}

/// Default tolerance 25 % of 1 ms, 10 ms = 10 periods to latch: a tick running at half
/// the rate trips on its 10th period, one skipped interrupt (a 2 ms period) never does,
/// and jitter inside ±25 % never counts.
#[test]
fn a_control_period_off_for_the_timing_fault_time_latches() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    for k in 0..200 {
        // One late tick in every ten, and ±240 µs of jitter on the others.
        let us = match k % 10 {
            0 => 2000,
            1 => 760,
            _ => 1240,
        };
        let r = tick_after(&config, &mut state, &mut hw, us);
        assert_eq!(r.mode, Mode::Running, "period {k} ({us} µs)");
    }
    for k in 1..10 {
        let r = tick_after(&config, &mut state, &mut hw, 2000);
        assert_eq!(r.mode, Mode::Running, "tripped early, at slow period {k}");
    }
    let r = tick_after(&config, &mut state, &mut hw, 2000);
    assert_eq!(r.mode, Mode::Faulted(Fault::Timing));
    assert_eq!(hw.output, Some(DriveOutput::Brake));
    // Latched at the right rate again, until cleared and re-armed; the count starts
    // afresh.
    let r = tick_after(&config, &mut state, &mut hw, 1000);
    assert_eq!(r.mode, Mode::Faulted(Fault::Timing));
    clear_and_arm(&config, &mut state, &mut hw);
    for _ in 0..9 {
        let r = tick_after(&config, &mut state, &mut hw, 500);
        assert_eq!(r.mode, Mode::Running);
    }
    // Too fast trips as well (a timer set to 2 kHz).
    let r = tick_after(&config, &mut state, &mut hw, 500);
    assert_eq!(r.mode, Mode::Faulted(Fault::Timing));
}

/// A wheel whose encoder counts the other way (or whose motor leads are swapped) moves
/// against the torque the law applies: the direction fault latches within the stale time
/// plus the streak's speed-up, long before the over-speed limit. Driven normally (the
/// bench turns the counts as the torque says), nothing latches.
#[test]
fn a_wheel_moving_against_its_torque_latches_the_direction_fault() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    // The law pushes forwards (reference 5 rad/s); the right wheel turns backwards,
    // gaining 0.01 rad/s per period (a quarter count more each period).
    let k = 0.038_349_52_f64; // rad/s per count per period
    let (mut angle, mut sent) = (0.0_f64, 0_i64);
    let mut latched_at = None;
    for n in 1..=200_u32 {
        angle += -0.01 * f64::from(n) / k;
        #[allow(clippy::cast_possible_truncation)]
        let target = angle.round() as i64;
        #[allow(clippy::cast_possible_truncation)]
        let delta = Wheels::new((target - sent) as i32, 0);
        sent = target;
        let r = tick(&config, &mut state, &mut hw, delta, Some(reference(5.0)));
        if r.mode != Mode::Running {
            assert_eq!(r.mode, Mode::Faulted(Fault::Direction(Side::Right)));
            assert!(r.w.right.abs() < 2.0, "{:?}", r.w);
            latched_at = Some(n);
            break;
        }
    }
    let n = latched_at.unwrap_or_else(|| panic!("no direction fault in 200 periods"));
    // The stale time (50 periods) plus the periods to gain 0.2 rad/s against the model.
    assert!((50..=80).contains(&n), "latched at period {n}");
}

/// The latch cleared, then an `Arm`: the record of the `Arm`'s tick.
fn clear_and_arm(
    config: &AppConfig<f32>,
    state: &mut AppState<f32>,
    hw: &mut Bench,
) -> ndo_smc_app::TickRecord {
    tick(config, state, hw, STILL, Some(Command::ClearFaults));
    tick(config, state, hw, STILL, Some(Command::Arm))
}
