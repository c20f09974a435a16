//! Every builder on arbitrary physical inputs, for f32 and I16F16: it must return `Ok`
//! or a typed error (never panic), the error must display, and whatever it accepts must
//! run one nominal step with a finite torque within the limits.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/core/tests/common/fixtures.rs"]
mod fixtures;
use fixtures::nominal;
use ndo_smc::{
    I16F16, InertiaMode, NdoConfig, NominalModel, OuterLoop, PiConfig, PiGains, PiState, Pose,
    ReferenceState, Scalar, SmcConfig, SmcState, Wheels,
};
use ndo_smc_fuzz::{
    Bytes, input_limits, kanayama_gains, observer_gains, pi_gains, pose_limits, robot_params,
    smc_gains,
};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let params = robot_params(&mut b);
    let model = match NominalModel::new(&params) {
        Ok(m) => m,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let period = b.param(1.0e-3);
    let smc = smc_gains(&mut b);
    let obs = observer_gains(&mut b);
    let pi = pi_gains(&mut b);
    let bandwidth = b.param(25.0);
    let kan = kanayama_gains(&mut b);
    let limits = input_limits(&mut b);
    let pose = pose_limits(&mut b);

    velocity::<f32>(&model, &smc, &obs, &pi, bandwidth, &limits, period);
    velocity::<I16F16>(&model, &smc, &obs, &pi, bandwidth, &limits, period);
    match NdoConfig::<f32>::new(&model, &obs, period) {
        Ok(o) => assert!(o.beta().is_finite() && o.c() > 0.0),
        Err(e) => drop(e.to_string()),
    }
    match OuterLoop::new(&model, &kan) {
        Ok(o) => {
            let _ = o.with_limits(&pose).map_err(|e| e.to_string());
            let r = ReferenceState {
                pose: Pose {
                    x: 4.0,
                    y: 2.0,
                    theta: 1.5,
                },
                v: 0.8,
                omega: 0.4,
                v_dot: 0.0,
                omega_dot: 0.0,
            };
            let out = o.step(
                &r,
                &Pose {
                    x: 4.0,
                    y: 2.0,
                    theta: 1.5,
                },
                Wheels::splat(0.0),
            );
            assert!(
                out.w_ref.right.is_finite() && out.w_ref_dot.left.is_finite(),
                "{out:?}"
            );
        }
        Err(e) => drop(e.to_string()),
    }
});

fn ok_torque<S: Scalar>(t: Wheels<S>, (lo, hi): (Wheels<S>, Wheels<S>)) -> bool {
    t.right.to_f64().is_finite()
        && t.left.to_f64().is_finite()
        && t.right >= lo.right
        && t.right <= hi.right
        && t.left >= lo.left
        && t.left <= hi.left
}

fn velocity<S: Scalar>(
    model: &NominalModel,
    smc: &ndo_smc::SmcGains,
    obs: &ndo_smc::ObserverGains,
    pi: &PiGains,
    bandwidth: f32,
    limits: &ndo_smc::InputLimits,
    period: f32,
) {
    for o in [None, Some(obs)] {
        match SmcConfig::<S>::new(model, smc, o, period) {
            Ok(c) => {
                let c = c.with_input_limits(limits).unwrap_or(c);
                let rec = c.step(&mut SmcState::new(&c, nominal::<S>().w), &nominal());
                assert!(ok_torque(rec.torque, c.torque_limits()), "{rec:?}");
            }
            Err(e) => drop(e.to_string()),
        }
    }
    for g in [
        *pi,
        PiGains::tuned_on_mode(model, InertiaMode::Yaw, bandwidth),
    ] {
        match PiConfig::<S>::new(model, &g, period) {
            Ok(c) => {
                let c = c.with_input_limits(limits).unwrap_or(c);
                let rec = c.step(&mut PiState::new(), &nominal());
                assert!(ok_torque(rec.torque, c.torque_limits()), "{rec:?}");
            }
            Err(e) => drop(e.to_string()),
        }
    }
}
