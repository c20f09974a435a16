//! After the command timeout the reference ramps to zero and the drive stops; only an
//! `Arm` drives again. The stop is coast, brake or holding zero, as configured.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

mod common;

use common::Bench;
use ndo_smc_app::{
    AppConfig, AppParams, AppState, Command, DriveOutput, LinkLoss, Mode, Refusal, SafeOutput,
    TickRecord, Wheels,
};

fn reference(w: f32) -> Command {
    Command::Reference {
        w_ref: Wheels::splat(w),
        w_ref_dot: Wheels::splat(0.0),
    }
}

struct Rig {
    config: AppConfig<f32>,
    state: AppState<f32>,
    hw: Bench,
}

impl Rig {
    fn new(link_loss: LinkLoss, safe_output: SafeOutput) -> Self {
        let mut p = AppParams::default();
        p.safety.link_loss = link_loss;
        p.safety.safe_output = safe_output;
        let config = AppConfig::<f32>::new(&p).unwrap();
        let hw = Bench::new();
        let state = AppState::new(&config, hw.counts, hw.now);
        Self { config, state, hw }
    }

    /// One 1 ms period, the wheels creeping (keeps the stale-encoder check quiet).
    fn tick(&mut self, command: Option<Command>) -> TickRecord {
        self.hw.advance(Wheels::new(1, -1), 1000);
        self.config.tick(&mut self.state, &mut self.hw, command)
    }

    /// Ticks without commands until the drive stops; returns the ticks it took.
    fn run_silent_until_stopped(&mut self) -> usize {
        for k in 1..=2000 {
            let r = self.tick(None);
            if r.link_lost {
                assert_eq!(r.mode, Mode::Disarmed);
                assert_eq!(r.w_ref, Wheels::splat(0.0));
                return k;
            }
            assert_eq!(r.mode, Mode::Running, "tick {k}");
        }
        panic!("the drive never stopped");
    }
}

#[test]
fn silence_ramps_to_zero_then_brakes_and_a_late_reference_does_not_move_the_robot() {
    let mut rig = Rig::new(LinkLoss::Brake, SafeOutput::Coast);
    rig.tick(Some(Command::Arm));
    rig.tick(Some(reference(2.0)));
    // 100 ms timeout, then 2 rad/s at 20 rad/s² = 100 ms of ramp.
    let k = rig.run_silent_until_stopped();
    assert!((199..=203).contains(&k), "{k}");
    let r = rig.tick(None);
    assert_eq!(
        r.output,
        DriveOutput::Brake,
        "link loss brakes, not the coast safe output"
    );
    // The host comes back with a reference: refused, nothing moves.
    assert_eq!(
        rig.config.command(&mut rig.state, reference(3.0)),
        Err(Refusal::NotRunning)
    );
    let r = rig.tick(Some(reference(3.0)));
    assert_eq!(r.w_ref, Wheels::splat(0.0));
    assert_eq!(r.output, DriveOutput::Brake);
    assert_eq!(rig.state.rejected_commands(), 2);
    // Arm, then the reference is taken.
    rig.tick(Some(Command::Arm));
    let r = rig.tick(Some(reference(3.0)));
    assert_eq!((r.mode, r.link_lost), (Mode::Running, false));
    assert_eq!(r.w_ref, Wheels::splat(3.0));
}

#[test]
fn arming_and_falling_silent_also_stops() {
    let mut rig = Rig::new(LinkLoss::Coast, SafeOutput::Brake);
    rig.tick(Some(Command::Arm));
    let k = rig.run_silent_until_stopped();
    // Timeout 100 ms from the arming; the reference is already at zero.
    assert!((100..=102).contains(&k), "{k}");
    assert_eq!(rig.tick(None).output, DriveOutput::Coast);
}

#[test]
fn hold_zero_keeps_the_loop_running_at_zero_until_armed_again() {
    let mut rig = Rig::new(LinkLoss::HoldZero, SafeOutput::Brake);
    rig.tick(Some(Command::Arm));
    rig.tick(Some(reference(1.0)));
    rig.run_silent_until_stopped();
    for _ in 0..20 {
        let r = rig.tick(Some(reference(5.0)));
        assert!(matches!(r.output, DriveOutput::Run(_)), "{:?}", r.output);
        assert_eq!(
            r.w_ref,
            Wheels::splat(0.0),
            "references refused while stopped"
        );
        assert!(r.link_lost);
    }
    let z = rig.state.controller().z();
    rig.config.command(&mut rig.state, Command::Arm).unwrap();
    // The loop was running: arming keeps the observer, so the torque does not jump.
    assert_eq!(rig.state.controller().z(), z);
    assert_eq!(rig.state.mode(), Mode::Running);
    let r = rig.tick(Some(reference(1.0)));
    assert_eq!(r.w_ref, Wheels::splat(1.0));
}

#[test]
fn disarm_brake_and_clear_faults_end_the_link_loss_stop() {
    let mut rig = Rig::new(LinkLoss::HoldZero, SafeOutput::Coast);
    rig.tick(Some(Command::Arm));
    rig.run_silent_until_stopped();
    let r = rig.tick(Some(Command::Disarm));
    assert!(!r.link_lost);
    assert_eq!(r.output, DriveOutput::Coast);
    let r = rig.tick(Some(Command::Brake));
    assert_eq!(
        r.output,
        DriveOutput::Brake,
        "brake whatever the safe output"
    );
    let r = rig.tick(Some(Command::Disarm));
    assert_eq!(r.output, DriveOutput::Coast);

    rig.tick(Some(Command::Arm));
    rig.run_silent_until_stopped();
    let r = rig.tick(Some(Command::ClearFaults));
    assert_eq!((r.mode, r.link_lost), (Mode::Disarmed, false));
    assert_eq!(r.output, DriveOutput::Coast);
}

#[test]
fn references_in_time_never_stop_the_drive() {
    let mut rig = Rig::new(LinkLoss::Brake, SafeOutput::Brake);
    rig.tick(Some(Command::Arm));
    for k in 0..3000 {
        let command = (k % 50 == 0).then(|| reference(1.0));
        let r = rig.tick(command);
        assert!(!r.link_lost && r.mode == Mode::Running, "tick {k}");
    }
}
