//! Sequences of SMC / SMC-NDO / PI steps (f32 and I16F16) on arbitrary configurations,
//! inputs, resets and observer retunes. Checks after every step: the torque is within
//! its limits; a rejected input gives exactly the safe torque and leaves the state alone;
//! every output and state value is finite. SMC ops 224–239 run `step_within` with an
//! arbitrary deliverable range: the torque must also stay inside the range as narrowed
//! into the limits.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ndo_smc::{
    I16F16, InputLimits, NominalModel, PiConfig, PiState, Scalar, SmcConfig, SmcState, StepRecord,
    TorqueRange, VelocityInput, Wheels,
};
use ndo_smc_fuzz::{Bytes, input_limits, observer_gains, pi_gains, robot_params, smc_gains};

/// Steps per input at most, so one case stays fast.
const MAX_STEPS: usize = 4096;

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let head = b.u8();
    let Ok(model) = NominalModel::new(&robot_params(&mut b)) else {
        return;
    };
    let period = b.param(1.0e-3);
    let limits = (head & 0x10 != 0).then(|| input_limits(&mut b));
    match head % 4 {
        0 => smc::<f32>(&mut b, &model, period, limits.as_ref(), head),
        1 => smc::<I16F16>(&mut b, &model, period, limits.as_ref(), head),
        2 => pi::<f32>(&mut b, &model, period, limits.as_ref()),
        _ => pi::<I16F16>(&mut b, &model, period, limits.as_ref()),
    }
});

fn input<S: Scalar>(b: &mut Bytes) -> VelocityInput<S> {
    let q = |w: Wheels<f32>| w.map(S::from_f32);
    VelocityInput {
        w: q(b.wheels(40.0)),
        w_ref: q(b.wheels(40.0)),
        w_ref_dot: q(b.wheels(400.0)),
    }
}

fn finite<S: Scalar>(w: Wheels<S>) -> bool {
    w.right.to_f64().is_finite() && w.left.to_f64().is_finite()
}

fn within<S: Scalar>(t: Wheels<S>, (lo, hi): (Wheels<S>, Wheels<S>)) -> bool {
    t.right >= lo.right && t.right <= hi.right && t.left >= lo.left && t.left <= hi.left
}

fn check<S: Scalar>(
    rec: &StepRecord<S>,
    limits: (Wheels<S>, Wheels<S>),
    safe: Wheels<S>,
    rejected: bool,
) {
    assert!(
        within(rec.torque, limits),
        "torque outside its limits: {rec:?}"
    );
    assert!(finite(rec.d_hat), "{rec:?}");
    if rejected {
        assert_eq!(
            rec.torque, safe,
            "a rejected input must give the safe torque"
        );
        assert_eq!(rec.torque_unsat, safe);
    } else {
        assert!(finite(rec.torque_unsat) && finite(rec.s), "{rec:?}");
    }
}

/// The limits narrowed to `range`, checked against what `TorqueRange` promises: never
/// outside the limits, and exactly the range where it lies inside them.
fn narrowed<S: Scalar>(
    limits: (Wheels<S>, Wheels<S>),
    range: &TorqueRange<S>,
) -> (Wheels<S>, Wheels<S>) {
    let n = range.narrow(limits.0, limits.1);
    assert!(
        within(n.0, limits) && within(n.1, limits),
        "{n:?} leaves {limits:?}"
    );
    let inside = |min: S, max: S, lo: S, hi: S| lo <= min && min <= max && max <= hi;
    if inside(
        range.min.right,
        range.max.right,
        limits.0.right,
        limits.1.right,
    ) {
        assert!(n.0.right == range.min.right && n.1.right == range.max.right);
    }
    if inside(range.min.left, range.max.left, limits.0.left, limits.1.left) {
        assert!(n.0.left == range.min.left && n.1.left == range.max.left);
    }
    n
}

fn with_limits<C>(
    c: C,
    l: Option<&InputLimits>,
    set: impl Fn(C, &InputLimits) -> Option<C>,
) -> Option<C> {
    match l {
        Some(l) => set(c, l),
        None => Some(c),
    }
}

fn smc<S: Scalar>(
    b: &mut Bytes,
    model: &NominalModel,
    period: f32,
    limits: Option<&InputLimits>,
    head: u8,
) {
    let gains = smc_gains(b);
    let obs = (head & 0x20 == 0).then(|| observer_gains(b));
    let build = |o: Option<&ndo_smc::ObserverGains>| {
        SmcConfig::<S>::new(model, &gains, o, period)
            .ok()
            .and_then(|c| with_limits(c, limits, |c, l| c.with_input_limits(l).ok()))
    };
    let Some(mut cur) = build(obs.as_ref()) else {
        return;
    };
    // A second config with another observer gain, for live retunes.
    let mut alt = build(Some(&observer_gains(b)));
    let q = |w: Wheels<f32>| w.map(S::from_f32);
    let mut st = SmcState::new(&cur, q(b.wheels(40.0)));
    for _ in 0..MAX_STEPS {
        if b.is_empty() {
            break;
        }
        match b.u8() {
            op @ 0..240 => {
                // Ops 224–239: clamped to an arbitrary deliverable range as well.
                let available = (op >= 224).then(|| TorqueRange {
                    min: q(b.wheels(5.0)),
                    max: q(b.wheels(5.0)),
                });
                let before = st;
                let input = input(b);
                let (rec, (lo, hi)) = match &available {
                    Some(a) => (
                        cur.step_within(&mut st, &input, a),
                        narrowed(cur.torque_limits(), a),
                    ),
                    None => (cur.step(&mut st, &input), cur.torque_limits()),
                };
                let rejected = !st.fault().is_empty();
                let safe = Wheels::new(
                    S::ZERO.clamp_to(lo.right, hi.right),
                    S::ZERO.clamp_to(lo.left, hi.left),
                );
                assert!(available.is_some() || safe == cur.safe_torque());
                check(&rec, cur.torque_limits(), safe, rejected);
                assert!(within(rec.torque, (lo, hi)), "outside the range: {rec:?}");
                if rejected {
                    assert_eq!(
                        st.z(),
                        before.z(),
                        "the observer absorbed a rejected sample"
                    );
                }
                assert!(finite(st.z()), "{st:?}");
            }
            240..248 => st.reset(&cur, q(b.wheels(40.0))),
            _ => {
                if let Some(a) = alt.as_mut() {
                    st.retune(&cur, a, q(b.wheels(40.0)));
                    core::mem::swap(&mut cur, a);
                }
            }
        }
    }
}

fn pi<S: Scalar>(b: &mut Bytes, model: &NominalModel, period: f32, limits: Option<&InputLimits>) {
    let Some(cfg) = PiConfig::<S>::new(model, &pi_gains(b), period)
        .ok()
        .and_then(|c| with_limits(c, limits, |c, l| c.with_input_limits(l).ok()))
    else {
        return;
    };
    let q = |w: Wheels<f32>| w.map(S::from_f32);
    let mut st = PiState::with_integral(q(b.wheels(3.0)));
    for _ in 0..MAX_STEPS {
        if b.is_empty() {
            break;
        }
        if b.u8() < 248 {
            let before = st;
            let rec = cfg.step(&mut st, &input(b));
            let rejected = !st.fault().is_empty();
            check(&rec, cfg.torque_limits(), cfg.safe_torque(), rejected);
            if rejected {
                assert_eq!(
                    st.integral(),
                    before.integral(),
                    "the integral absorbed a rejected sample"
                );
            }
            assert!(finite(st.integral()), "{st:?}");
        } else {
            st.reset();
        }
    }
}
