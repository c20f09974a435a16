//! Commissioning on the board's side: the open-loop test (accepted only while disarmed
//! and not faulted, clamped, bounded in time, stopped by link loss and over-speed) and
//! the confirmed polarity that closed-loop `Arm` needs (kept by a save, lost by a
//! rewiring or a factory reset).

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

mod common;

use common::{Bench, STILL, setup, tick};
use ndo_smc_app::link::{
    Answer, BoardInfo, Deferred, ParamStore, RECORD_MAX, RamFlash, Service, Settings, apply_group,
    confirm_rule, group_of,
};
use ndo_smc_app::{
    AppConfig, AppParams, AppState, Command, DriveOutput, Fault, LinkLoss, Mode, MotorParams,
    OPEN_LOOP_MAX_S, OPEN_LOOP_TORQUE_MAX, Refusal, Side, TickRecord, Wheels,
};
use ndo_smc_protocol::link::{
    BoardMessage, DriveState, FaultFlags, LinkCounters, ParamGroup, Params, Rejection, Request,
};

/// One tick at rest with an open-loop torque of (`right`, `left`) [N m].
fn open_loop_tick(
    config: &AppConfig<f32>,
    state: &mut AppState<f32>,
    hw: &mut Bench,
    right: f32,
    left: f32,
) -> TickRecord {
    tick(config, state, hw, STILL, Some(open_loop(right, left)))
}

fn open_loop(right: f32, left: f32) -> Command {
    Command::OpenLoop {
        torque: Wheels::new(right, left),
    }
}

/// Duty per N m at standstill of the default motor: 1 N m per volt on 24 V.
fn duty_of(torque: f32) -> f32 {
    let m = MotorParams::default();
    let per_volt = m.torque_constant * m.gear_ratio * m.gear_efficiency / m.resistance;
    torque / per_volt / m.supply_voltage
}

#[test]
fn open_loop_drives_the_duty_of_the_torque_and_mirrors_the_left_motor() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    let r = open_loop_tick(&config, &mut state, &mut hw, 0.3, 0.0);
    assert_eq!(r.mode, Mode::OpenLoop);
    assert!((r.torque.right - 0.3).abs() < 1e-6, "{r:?}");
    let Some(DriveOutput::Run(d)) = hw.output else {
        panic!("{:?}", hw.output)
    };
    assert!((d.right - duty_of(0.3)).abs() < 1e-6, "{d:?}");
    assert_eq!(d.left, 0.0);
    // The left motor is mirrored in the defaults: a positive torque is a negative duty.
    open_loop_tick(&config, &mut state, &mut hw, 0.0, 0.3);
    let Some(DriveOutput::Run(d)) = hw.output else {
        panic!("{:?}", hw.output)
    };
    assert!((d.left + duty_of(0.3)).abs() < 1e-6, "{d:?}");
}

#[test]
fn open_loop_torque_is_clamped_to_the_open_loop_limit() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    let r = open_loop_tick(&config, &mut state, &mut hw, 10.0, -7.0);
    assert_eq!(
        r.torque,
        Wheels::new(OPEN_LOOP_TORQUE_MAX, -OPEN_LOOP_TORQUE_MAX)
    );
    let Some(DriveOutput::Run(d)) = hw.output else {
        panic!("{:?}", hw.output)
    };
    assert!(
        (d.right - duty_of(OPEN_LOOP_TORQUE_MAX)).abs() < 1e-6,
        "{d:?}"
    );
    // Within a robot whose torque limit is below the open-loop limit, that limit holds.
    let mut p = AppParams::default();
    p.robot.torque_max = Wheels::splat(0.4);
    p.robot.torque_min = Wheels::splat(-0.4);
    let (config, mut state, mut hw) = setup(&p);
    let r = open_loop_tick(&config, &mut state, &mut hw, 10.0, -7.0);
    assert_eq!(r.torque, Wheels::new(0.4, -0.4));
    assert_eq!(
        config.command(&mut state, open_loop(f32::NAN, 0.0)),
        Err(Refusal::NonFinite)
    );
}

#[test]
fn open_loop_is_refused_while_armed_or_faulted() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    assert_eq!(
        config.command(&mut state, open_loop(0.3, 0.0)),
        Err(Refusal::Driving)
    );
    assert_eq!(state.mode(), Mode::Running);
    tick(&config, &mut state, &mut hw, STILL, Some(Command::Disarm));
    // Over speed in open loop latches as in closed loop (the check stays on) ...
    open_loop_tick(&config, &mut state, &mut hw, 0.3, 0.0);
    let r = tick(&config, &mut state, &mut hw, Wheels::new(5000, 0), None);
    assert_eq!(r.mode, Mode::Faulted(Fault::OverSpeed(Side::Right)));
    assert!(!matches!(r.output, DriveOutput::Run(_)), "{r:?}");
    // ... and a latched fault refuses the next test until it is cleared.
    assert_eq!(
        config.command(&mut state, open_loop(0.3, 0.0)),
        Err(Refusal::FaultLatched(Fault::OverSpeed(Side::Right)))
    );
    config.command(&mut state, Command::ClearFaults).unwrap();
    assert_eq!(config.command(&mut state, open_loop(0.3, 0.0)), Ok(()));
}

#[test]
fn the_direction_check_is_off_in_open_loop_so_a_swapped_wheel_can_be_seen() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    // Counting backwards under a forward torque for 200 ms: a direction fault when
    // running, nothing in open loop.
    for _ in 0..200 {
        let r = tick(
            &config,
            &mut state,
            &mut hw,
            Wheels::new(-20, 0),
            Some(open_loop(0.5, 0.0)),
        );
        assert_eq!(r.mode, Mode::OpenLoop, "{r:?}");
    }
}

#[test]
fn open_loop_stops_on_its_own_after_its_time_limit() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    let limit_ticks = (OPEN_LOOP_MAX_S * 1000.0) as u32;
    let mut stopped_at = None;
    for k in 1..=limit_ticks + 10 {
        // The host keeps asking, every tick.
        let r = open_loop_tick(&config, &mut state, &mut hw, 0.3, 0.3);
        if r.mode != Mode::OpenLoop {
            assert_eq!((r.mode, r.link_lost), (Mode::Disarmed, false), "{r:?}");
            assert_eq!(r.output, DriveOutput::Brake);
            stopped_at = Some(k);
            break;
        }
    }
    // The first tick started the test; the limit counts from there.
    assert_eq!(stopped_at, Some(limit_ticks + 1));
    // A new request starts a new test.
    let r = open_loop_tick(&config, &mut state, &mut hw, 0.3, 0.3);
    assert_eq!(r.mode, Mode::OpenLoop);
}

#[test]
fn open_loop_stops_when_the_host_goes_quiet() {
    let (config, mut state, mut hw) = setup(&AppParams::default());
    open_loop_tick(&config, &mut state, &mut hw, 0.3, 0.0);
    // The default command timeout: 100 ms.
    for k in 1..=99 {
        let r = tick(&config, &mut state, &mut hw, STILL, None);
        assert_eq!(r.mode, Mode::OpenLoop, "tick {k}");
    }
    let r = tick(&config, &mut state, &mut hw, STILL, None);
    assert_eq!((r.mode, r.link_lost), (Mode::Disarmed, true), "{r:?}");
    assert_eq!(r.output, DriveOutput::Brake);
}

#[test]
fn a_link_loss_in_open_loop_never_starts_the_loop_holding_zero() {
    let mut p = AppParams::default();
    p.safety.link_loss = LinkLoss::HoldZero;
    let (config, mut state, mut hw) = setup(&p);
    open_loop_tick(&config, &mut state, &mut hw, 0.3, 0.0);
    for _ in 0..150 {
        tick(&config, &mut state, &mut hw, STILL, None);
    }
    let r = tick(&config, &mut state, &mut hw, STILL, None);
    assert_eq!((r.mode, r.link_lost), (Mode::Disarmed, true), "{r:?}");
    assert_eq!(r.output, DriveOutput::Brake);
    assert!(!config.drives(&state));
}

#[test]
fn arm_is_refused_until_the_polarity_is_confirmed() {
    let mut p = AppParams::default();
    p.encoder.polarity_confirmed = false;
    let (config, mut state, mut hw) = setup(&p);
    let r = tick(&config, &mut state, &mut hw, STILL, Some(Command::Arm));
    assert_eq!(r.mode, Mode::Disarmed);
    assert_eq!(
        config.command(&mut state, Command::Arm),
        Err(Refusal::PolarityUnconfirmed)
    );
    assert!(
        Refusal::PolarityUnconfirmed
            .to_string()
            .contains("commission")
    );
    // The open-loop test, which finds the polarity, is accepted.
    assert_eq!(config.command(&mut state, open_loop(0.3, 0.0)), Ok(()));
    p.encoder.polarity_confirmed = true;
    let (config, mut state, _) = setup(&p);
    assert_eq!(config.command(&mut state, Command::Arm), Ok(()));
}

// The link service.

const INFO: BoardInfo = BoardInfo {
    board: "test-bench",
    firmware: "0.1.0",
    control_hz: 1000,
};

/// A real board's defaults: polarity unconfirmed.
fn real_defaults() -> Settings {
    let mut s = Settings::defaults(0.001);
    s.params.encoder.polarity_confirmed = false;
    s
}

type Store = ParamStore<RamFlash<RECORD_MAX>>;

/// The service as a board starts it from `flash`.
fn boot(flash: RamFlash<RECORD_MAX>) -> (Service, Store, Bench) {
    let hw = Bench::new();
    let (store, loaded) = ParamStore::open(flash, &real_defaults());
    let (stored, blank) = loaded.for_start();
    let s = Service::start(
        stored,
        blank,
        &real_defaults(),
        INFO,
        FaultFlags::default(),
        hw.counts,
        hw.now,
    )
    .unwrap();
    (s, store, hw)
}

/// `handle`, with a parameter change built and adopted at once (`Service::apply_now`, the
/// simulated board's path): the answer the board gives once the change is swapped in.
fn handle_now(s: &mut Service, seq: u32, request: Request) -> Answer {
    match s.handle(seq, request) {
        Answer::Defer(Deferred::Apply { seq, candidate }) => {
            Answer::Reply(s.apply_now(seq, &candidate))
        }
        other => other,
    }
}

fn refused(answer: Answer) -> Rejection {
    match answer {
        Answer::Reply(BoardMessage::Rejected { reason, .. }) => reason,
        other => panic!("{other:?}"),
    }
}

fn done(answer: &Answer) -> bool {
    matches!(answer, Answer::Reply(BoardMessage::Ack { .. }))
}

fn encoder_group(s: &Service, invert: [bool; 2], confirmed: bool) -> Params {
    let Params::Encoder(mut e) = group_of(s.settings(), ParamGroup::Encoder) else {
        panic!()
    };
    e.invert = invert;
    e.polarity_confirmed = confirmed;
    Params::Encoder(e)
}

#[test]
fn the_service_refuses_arm_with_the_reason_and_reports_open_loop_in_telemetry() {
    let (mut s, _store, mut hw) = boot(RamFlash::new());
    match refused(s.handle(1, Request::Arm)) {
        Rejection::WrongState(r) => assert!(r.contains("polarity not confirmed"), "{r}"),
        other => panic!("{other:?}"),
    }
    assert!(done(&s.handle(2, Request::OpenLoop { torque: [0.2, 0.0] })));
    let r = s.tick(&mut hw);
    assert_eq!(
        s.sample(&r, LinkCounters::default()).state,
        DriveState::OpenLoop
    );
    // No save while the bridges are driven.
    assert!(matches!(
        refused(s.handle(3, Request::SaveParams)),
        Rejection::WrongState(_)
    ));
    assert!(done(&s.handle(4, Request::Disarm)));
}

#[test]
fn a_confirmed_polarity_survives_save_and_reload_and_a_factory_reset_clears_it() {
    let (mut s, mut store, _) = boot(RamFlash::new());
    // Commissioning: unconfirm, then the new encoder.invert with the flag.
    let unconfirm = Request::SetParams(encoder_group(&s, [true, true], false));
    assert!(done(&handle_now(&mut s, 1, unconfirm)));
    let confirm = Request::SetParams(encoder_group(&s, [true, true], true));
    assert!(done(&handle_now(&mut s, 2, confirm)));
    assert!(s.settings().params.encoder.polarity_confirmed);
    let Answer::Defer(Deferred::Save { settings, .. }) = s.handle(3, Request::SaveParams) else {
        panic!()
    };
    store.save(&settings).unwrap();
    s.save_finished(Ok(1));

    let (mut s, mut store, _) = boot(store.flash_mut().clone());
    let e = &s.settings().params.encoder;
    assert!(e.polarity_confirmed && e.invert == [true, true]);
    assert!(done(&s.handle(1, Request::Arm)));
    assert!(done(&s.handle(2, Request::Disarm)));

    let Answer::Defer(Deferred::Restart { erase: true, .. }) = s.handle(3, Request::FactoryReset)
    else {
        panic!()
    };
    store.erase_all().unwrap();
    let (mut s, _, _) = boot(store.flash_mut().clone());
    assert!(!s.settings().params.encoder.polarity_confirmed);
    assert!(matches!(
        refused(s.handle(1, Request::Arm)),
        Rejection::WrongState(_)
    ));
}

#[test]
fn a_changed_invert_without_the_flag_clears_the_confirmation() {
    let mut confirmed = real_defaults();
    confirmed.params.encoder.polarity_confirmed = true;
    // `set encoder.invert=…` sends the group with the flag it read: cleared.
    let mut e = group_of(&confirmed, ParamGroup::Encoder);
    if let Params::Encoder(w) = &mut e {
        w.invert[0] = !w.invert[0];
    }
    let after = confirm_rule(&confirmed, apply_group(&confirmed, &e));
    assert!(!after.params.encoder.polarity_confirmed);
    // So does a changed motor.invert.
    let mut m = group_of(&confirmed, ParamGroup::Motor);
    if let Params::Motor(w) = &mut m {
        w.invert[1] = !w.invert[1];
    }
    let after = confirm_rule(&confirmed, apply_group(&confirmed, &m));
    assert!(!after.params.encoder.polarity_confirmed);
    // Another field leaves it alone.
    let mut g = group_of(&confirmed, ParamGroup::Motor);
    if let Params::Motor(w) = &mut g {
        w.max_duty = 0.9;
    }
    let after = confirm_rule(&confirmed, apply_group(&confirmed, &g));
    assert!(after.params.encoder.polarity_confirmed);
}
