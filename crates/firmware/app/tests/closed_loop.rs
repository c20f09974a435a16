//! The application against a simulated drive (physics in `common`): tracking under a
//! load, the observer's benefit, and the observer staying honest while the supply
//! cannot deliver the torque asked for.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used
)]

mod common;

use common::{Plant, inertia, inverse};
use ndo_smc::Scalar;
use ndo_smc_app::{
    AppConfig, AppParams, AppState, Command, Hardware, MotorParams, TickRecord, Wheels,
};

/// Runs `seconds` at 1 kHz with `load` [N m] per wheel and a constant reference,
/// returning the records of the last `tail` periods.
fn run<S: Scalar>(
    params: &AppParams,
    load: [f64; 2],
    w_ref: f32,
    seconds: f64,
    tail: usize,
) -> (Vec<TickRecord>, Plant) {
    let config = AppConfig::<S>::new(params).unwrap();
    let mut plant = Plant::new(
        &params.robot,
        1.0,
        &params.motor,
        params.encoder.counts_per_rev,
        1000,
    );
    plant.load = load;
    let counts = plant.read_encoders();
    let mut state = AppState::new(&config, counts, plant.now_us());
    let n = (seconds * 1000.0) as usize;
    let mut records = Vec::new();
    for k in 0..n {
        let command = if k == 0 {
            Some(Command::Arm)
        } else {
            Some(Command::Reference {
                w_ref: Wheels::splat(w_ref),
                w_ref_dot: Wheels::splat(0.0),
            })
        };
        let r = config.tick(&mut state, &mut plant, command);
        assert_eq!(state.fault(), None, "fault at period {k}: {r:?}");
        if k + tail >= n {
            records.push(r);
        }
        plant.step();
    }
    (records, plant)
}

fn mean(records: &[TickRecord], f: impl Fn(&TickRecord) -> f32) -> f64 {
    records.iter().map(|r| f64::from(f(r))).sum::<f64>() / records.len() as f64
}

/// Right load 0.5 N m, left 0.3 N m, reference 10 rad/s: the encoder counts wrap about
/// four times a second. SMC-NDO removes the steady error; plain SMC keeps
/// s ≈ −d/(λ + K/Φ) = −d/145 (tens of mrad/s here).
#[test]
fn smc_ndo_tracks_under_load_and_beats_plain_smc() {
    let load = [0.5, 0.3];
    let ndo = AppParams::default();
    let (rec, plant) = run::<f32>(&ndo, load, 10.0, 3.0, 500);
    let err_ndo = [
        mean(&rec, |r| r.w.right) - 10.0,
        mean(&rec, |r| r.w.left) - 10.0,
    ];
    // True speed (not the quantised measurement) at the end.
    assert!(
        (plant.w[0] - 10.0).abs() < 0.05 && (plant.w[1] - 10.0).abs() < 0.05,
        "{:?}",
        plant.w
    );
    assert!(
        err_ndo.iter().all(|e| e.abs() < 0.01),
        "SMC-NDO steady error {err_ndo:?}"
    );

    // d̂ converges to the load's disturbance d = −M_n⁻¹·τ_load.
    let d = plant.load_disturbance(inverse(inertia(&ndo.robot, 1.0)));
    let d_hat = [mean(&rec, |r| r.d_hat.right), mean(&rec, |r| r.d_hat.left)];
    for i in 0..2 {
        assert!(
            (d_hat[i] - d[i]).abs() < 0.05 * d[i].abs(),
            "d̂ {d_hat:?} vs d {d:?}"
        );
    }

    let smc = AppParams {
        observer: None,
        ..AppParams::default()
    };
    let (rec, _) = run::<f32>(&smc, load, 10.0, 3.0, 500);
    let err_smc = [
        mean(&rec, |r| r.w.right) - 10.0,
        mean(&rec, |r| r.w.left) - 10.0,
    ];
    for i in 0..2 {
        let predicted = d[i] / 145.0; // s = w − w_d = −(−d)/145… sign: d < 0 slows the wheel
        assert!(
            (err_smc[i] - predicted).abs() < 0.3 * predicted.abs(),
            "SMC steady error {err_smc:?}, predicted {predicted}"
        );
        assert!(err_smc[i].abs() > 5.0 * err_ndo[i].abs().max(1e-3));
    }
}

#[test]
fn the_fixed_point_law_runs_the_same_drive() {
    let (rec, plant) = run::<ndo_smc::I16F16>(&AppParams::default(), [0.5, 0.3], 10.0, 3.0, 500);
    assert!(
        (plant.w[0] - 10.0).abs() < 0.05 && (plant.w[1] - 10.0).abs() < 0.05,
        "{:?}",
        plant.w
    );
    assert!((mean(&rec, |r| r.w.right) - 10.0).abs() < 0.02);
}

/// A 6 V supply cannot hold 10 rad/s: back-EMF alone needs 10 V. The duty saturates for
/// good, the wheel settles where 6 − w = load + b_w·w, and — because the observer is fed
/// the delivered torque — d̂ still equals the real disturbance instead of absorbing the
/// missing (3 N m − delivered) torque, which would be tens of rad/s² here.
#[test]
fn observer_stays_on_the_real_disturbance_while_the_duty_is_saturated() {
    let params = AppParams {
        motor: MotorParams {
            supply_voltage: 6.0,
            ..MotorParams::default()
        },
        ..AppParams::default()
    };
    let load = [0.5, 0.5];
    let (rec, plant) = run::<f32>(&params, load, 10.0, 3.0, 500);
    assert!(rec.iter().all(|r| r.duty_saturated == Wheels::splat(true)));
    // 6 − w = 0.5 + 0.005·w → w = 5.5/1.005 = 5.4726 rad/s.
    let w_eq = 5.5 / 1.005;
    assert!((plant.w[0] - w_eq).abs() < 0.01, "{} vs {w_eq}", plant.w[0]);
    let d = plant.load_disturbance(inverse(inertia(&params.robot, 1.0)));
    let d_hat = [mean(&rec, |r| r.d_hat.right), mean(&rec, |r| r.d_hat.left)];
    for i in 0..2 {
        assert!(
            (d_hat[i] - d[i]).abs() < 0.05 * d[i].abs(),
            "d̂ {d_hat:?} vs d {d:?}"
        );
    }
}
