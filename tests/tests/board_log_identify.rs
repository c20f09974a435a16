//! The identification chain on the board's side: the excitation played to the firmware's
//! own service (the host's simulated board, 10× real time, over an in-process pipe), its
//! telemetry written by the host's CSV log, and `identify` on that file recovers the
//! simulated robot's wheel-space inertia (coupling included) and friction.

// Tests unwrap and panic freely: a panic is a test failure.
#![allow(clippy::unwrap_used, clippy::panic, missing_docs)]

use std::thread;
use std::time::Duration;

use ndo_smc_host::kinematics::Geometry;
use ndo_smc_host::pipe::pair;
use ndo_smc_host::protocol::{ParamGroup, Params, TelemetryWire};
use ndo_smc_host::sim::SimBoard;
use ndo_smc_host::trace::CsvLog;
use ndo_smc_host::{Client, ClientOptions};
use ndo_smc_sil::identify::excite::{ExcitationConfig, Profile};
use ndo_smc_sil::identify::log::Log;
use ndo_smc_sil::identify::pipeline::{IdentifyOptions, identify};

/// The simulated board's robot (`ndo_smc_host::sim`: the plant crate's robot built from
/// the board's parameters, the paper's 15 kg robot by default, on a flat floor): M_n's
/// diagonal and coupling [kg m²].
fn inertia() -> [[f64; 2]; 2] {
    ndo_smc::NominalModel::new(&ndo_smc::RobotParams::paper_figures())
        .unwrap()
        .inertia_f64()
}
/// Its viscous friction per wheel [N m s/rad].
const B: f64 = 0.005;
/// Board time per wall time (a debug build's simulation keeps up with 3×).
const SPEEDUP: f64 = 3.0;

#[test]
fn the_board_s_telemetry_log_identifies_its_wheels() {
    let (host, mut board_end) = pair();
    let board = thread::spawn(move || {
        SimBoard::new()
            .serve(&mut board_end, SPEEDUP, Some(Duration::from_secs(120)))
            .unwrap();
    });
    let options = ClientOptions {
        record: true,
        timeout: Duration::from_secs(2),
        ..ClientOptions::default()
    };
    let (mut client, _) = Client::connect(host, options).unwrap();
    let Params::Robot(robot) = client.get(ParamGroup::Robot).unwrap() else {
        panic!("robot group")
    };
    // 500 Hz, the rate docs/identify.md asks for; a generous command timeout, so that a
    // busy test machine's pause does not stop the drive.
    client
        .set(Params::Telemetry(TelemetryWire { rate_hz: 500 }))
        .unwrap();
    let Params::Safety(mut safety) = client.get(ParamGroup::Safety).unwrap() else {
        panic!("safety group")
    };
    safety.command_timeout_s = 2.0;
    // The default reference rate limit smooths the profile's steps, chirps and PRBS into
    // ramps that excite no inertia: identification needs it raised.
    safety.reference_rate_limit = 1000.0;
    client.set(Params::Safety(safety)).unwrap();

    let profile = Profile::excitation(&ExcitationConfig {
        max_wheel_speed: 10.0,
        duration_s: 12.0,
        ..ExcitationConfig::default()
    })
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("board_log.csv");
    let mut log = CsvLog::new(
        std::fs::File::create(&file).unwrap(),
        Geometry::from(&robot),
    )
    .unwrap();
    client.arm().unwrap();
    client.take_telemetry();
    // The profile runs on the board's clock (its telemetry time stamps), so a slow
    // simulation (a debug build, a busy machine) plays it the same way, only longer.
    let mut first_us = None;
    let mut board_time = 0.0;
    while board_time < profile.duration_s() {
        #[allow(clippy::cast_possible_truncation)] // rad/s to the wire's f32
        let w = profile.at(board_time).map(|x| x as f32);
        client.write(w, [0.0, 0.0]).unwrap();
        client.read().unwrap();
        for t in client.take_telemetry() {
            let t0 = *first_us.get_or_insert(t.t_us);
            board_time = f64::from(t.t_us.wrapping_sub(t0)) * 1e-6;
            log.push(&t).unwrap();
        }
        thread::sleep(Duration::from_millis(1));
    }
    client.disarm().unwrap();
    let rows = log.rows();
    log.finish().unwrap();
    drop(client);
    board.join().unwrap();
    // 12 s of board time at 500 Hz.
    assert!(rows >= 6000, "{rows} rows");

    let found = identify(&Log::read(&file).unwrap(), &IdentifyOptions::default()).unwrap();
    let e = &found.estimate;
    let d = e.inertia_diagonal.value;
    let k = e.inertia_coupling.value;
    let b = e.viscous_friction.value;
    let b_se = e.viscous_friction.std_error;
    eprintln!("d = {d}, k = {k}, b = {b} ± {b_se}");
    // Logged at every 2nd control period, the held-torque equation is off by a few per
    // cent (docs/identify.md: about 1.5 % on the SIL's 60 s logs at 500 Hz); here the
    // profile is 12 s and its references reach the board with the host's timing jitter,
    // which makes the torque jump within a logged interval: d comes out 1–6 % high, run
    // to run. So 8 % on the inertia (a log with the wrong columns, units or a smoothed
    // profile fails by far more, or is refused as not excited). The viscous torque is
    // about 1 % of the inertial one in 12 s of excitation, so b is judged by its own
    // standard error, five of them, as the jittered residuals are correlated and the
    // error understates the spread (b came out −0.1 to 1.9 × B in five runs; the SIL's drawn
    // robots check b_w to 10 %).
    let [[m00, m01], _] = inertia();
    assert!(
        (d / m00 - 1.0).abs() < 0.08,
        "d = {d} kg m², M_n[0][0] = {m00}"
    );
    assert!(
        (k / m01 - 1.0).abs() < 0.08,
        "k = {k} kg m², M_n[0][1] = {m01}: the wheels are coupled through the body"
    );
    assert!(
        (b - B).abs() < 5.0 * b_se && b_se < B,
        "b = {b} ± {b_se} N m s/rad, B = {B}"
    );
}
