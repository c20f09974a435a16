//! No command for the timeout ramps the references to zero at the configured rate.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used
)]

mod common;

use common::Bench;
use ndo_smc_app::{AppConfig, AppParams, AppState, Command, TickRecord, Wheels};

fn reference(right: f32, left: f32, dot: f32) -> Command {
    Command::Reference {
        w_ref: Wheels::new(right, left),
        w_ref_dot: Wheels::splat(dot),
    }
}

struct Rig {
    config: AppConfig<f32>,
    state: AppState<f32>,
    hw: Bench,
}

impl Rig {
    fn new(start_us: u32) -> Self {
        let config = AppConfig::<f32>::new(&AppParams::default()).unwrap();
        let mut hw = Bench::new();
        hw.now = start_us;
        let state = AppState::new(&config, hw.counts, hw.now);
        let mut rig = Self { config, state, hw };
        rig.tick(Some(Command::Arm));
        rig
    }

    /// One 1 ms period with the wheels creeping forwards by one count (the law's
    /// output is not looked at; the movement keeps the stale-encoder check quiet).
    fn tick(&mut self, command: Option<Command>) -> TickRecord {
        self.hw.advance(Wheels::new(1, -1), 1000);
        self.config.tick(&mut self.state, &mut self.hw, command)
    }
}

/// Timeout 100 ms; decel 20 rad/s², i.e. 0.02 rad/s per 1 ms period.
#[test]
fn references_hold_for_the_timeout_then_ramp_to_exactly_zero() {
    let mut rig = Rig::new(0);
    let r = rig.tick(Some(reference(1.0, -0.5, 0.3)));
    assert_eq!(r.w_ref, Wheels::new(1.0, -0.5));
    assert_eq!(r.w_ref_dot, Wheels::splat(0.3));
    // 100 ms after the command (ticks 1..=100 later) the command still holds.
    for k in 1..=100 {
        let r = rig.tick(None);
        assert_eq!(r.w_ref, Wheels::new(1.0, -0.5), "tick {k}");
        assert!(!r.command_timed_out);
    }
    // 101 ms: the ramp starts; the right wheel falls, the left rises, both at 20 rad/s².
    let mut right = vec![];
    let mut left = vec![];
    loop {
        let r = rig.tick(None);
        assert!(r.command_timed_out);
        assert_eq!(rig.state.fault(), None);
        right.push(r.w_ref.right);
        left.push(r.w_ref.left);
        if r.w_ref == Wheels::splat(0.0) {
            assert_eq!(r.w_ref_dot, Wheels::splat(0.0));
            break;
        }
        if r.w_ref.right != 0.0 {
            assert_eq!(r.w_ref_dot.right, -20.0);
        }
        if r.w_ref.left != 0.0 {
            assert_eq!(r.w_ref_dot.left, 20.0);
        }
        assert!(right.len() < 100, "ramp does not end");
    }
    assert!((right[0] - 0.98).abs() < 1e-6 && (left[0] + 0.48).abs() < 1e-6);
    for pair in right.windows(2).filter(|p| p[1] != 0.0) {
        assert!((pair[0] - pair[1] - 0.02).abs() < 1e-5, "{pair:?}");
    }
    // 1 rad/s at 20 rad/s² takes 50 ms (±1 period for rounding of the last step).
    assert!((49..=51).contains(&right.len()), "{}", right.len());
    let left_zero = left.iter().position(|&x| x == 0.0).unwrap();
    assert!((24..=26).contains(&left_zero), "{left_zero}");
    // Stays at rest.
    for _ in 0..10 {
        assert_eq!(rig.tick(None).w_ref, Wheels::splat(0.0));
    }
}

#[test]
fn a_fresh_command_during_the_ramp_takes_over_at_once() {
    let mut rig = Rig::new(0);
    rig.tick(Some(reference(2.0, 2.0, 0.0)));
    for _ in 0..110 {
        rig.tick(None);
    }
    let r = rig.tick(None);
    assert!(r.command_timed_out && r.w_ref.right < 2.0);
    let r = rig.tick(Some(reference(3.0, 3.0, 0.0)));
    assert!(!r.command_timed_out);
    assert_eq!(r.w_ref, Wheels::splat(3.0));
}

#[test]
fn commands_every_period_never_time_out() {
    let mut rig = Rig::new(0);
    for k in 0..1000 {
        let r = rig.tick(Some(reference(4.0, 4.0, 0.0)));
        assert!(!r.command_timed_out, "tick {k}");
        assert_eq!(r.w_ref, Wheels::splat(4.0));
    }
}

#[test]
fn the_timeout_survives_the_clock_wrap() {
    // Command 20 ms before the 32-bit µs clock wraps.
    let mut rig = Rig::new(u32::MAX - 20_000);
    rig.tick(Some(reference(1.0, 1.0, 0.0)));
    for k in 1..=100 {
        assert!(!rig.tick(None).command_timed_out, "tick {k}");
    }
    assert!(rig.tick(None).command_timed_out);
}

#[test]
fn a_timed_out_command_stays_timed_out_whatever_the_clock_does() {
    let mut rig = Rig::new(0);
    rig.tick(Some(reference(1.0, 1.0, 0.0)));
    for _ in 0..200 {
        rig.tick(None);
    }
    // Jump the clock so that `now − last_command` wraps back to a small number.
    rig.hw.now = rig.hw.now.wrapping_add(u32::MAX - 150_000);
    let r = rig.tick(None);
    assert!(r.command_timed_out);
    assert_eq!(r.w_ref, Wheels::splat(0.0));
}
