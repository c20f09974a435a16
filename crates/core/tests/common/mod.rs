//! Shared test helpers: the paper's configurations and an independent f64 plant.
#![allow(dead_code, missing_docs)]

pub mod fixtures;

use ndo_smc::{
    NominalModel, ObserverGains, RobotParams, Scalar, SmcConfig, SmcGains, StepRecord, Wheels,
};

pub const TS: f32 = 1.0e-3;

pub fn model() -> NominalModel {
    NominalModel::new(&RobotParams::paper_figures()).unwrap()
}

pub fn smc_ndo<S: Scalar>() -> SmcConfig<S> {
    SmcConfig::new(
        &model(),
        &SmcGains::paper(),
        Some(&ObserverGains::paper()),
        TS,
    )
    .unwrap()
}

pub fn smc<S: Scalar>() -> SmcConfig<S> {
    SmcConfig::new(&model(), &SmcGains::paper(), None, TS).unwrap()
}

/// M_n of paper-figures in closed form: T = [[r/2, r/2], [r/b, −r/b]] gives
/// M = m(r/2)²·[[1,1],[1,1]] + I(r/b)²·[[1,−1],[−1,1]] + I_w·I₂.
/// r = 0.05, b = 0.05: m(r/2)² = 15·0.000625 = 0.009375, I(r/b)² = 0.27.
/// Diagonal a = 0.009375 + 0.27 + 0.0075 = 0.286875, off-diagonal o = 0.009375 − 0.27 = −0.260625.
pub const M_DIAG: f64 = 0.286875;
pub const M_OFF: f64 = -0.260625;
pub const B_W: f64 = 0.005;

/// [[a, o], [o, a]]⁻¹ = [[a, −o], [−o, a]] / (a² − o²).
pub fn minv_closed_form() -> [[f64; 2]; 2] {
    let det = M_DIAG * M_DIAG - M_OFF * M_OFF;
    [[M_DIAG / det, -M_OFF / det], [-M_OFF / det, M_DIAG / det]]
}

pub fn mv(m: [[f64; 2]; 2], v: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * v[0] + m[0][1] * v[1],
        m[1][0] * v[0] + m[1][1] * v[1],
    ]
}

/// The test plant ẇ = M_n⁻¹(τ − b_w·w) + d, one RK4 step of `ts` with τ, d held.
pub fn plant_step(w: [f64; 2], tau: [f64; 2], d: [f64; 2], ts: f64) -> [f64; 2] {
    let minv = minv_closed_form();
    let f = |w: [f64; 2]| {
        let a = mv(minv, [tau[0] - B_W * w[0], tau[1] - B_W * w[1]]);
        [a[0] + d[0], a[1] + d[1]]
    };
    let add = |a: [f64; 2], k: [f64; 2], h: f64| [a[0] + h * k[0], a[1] + h * k[1]];
    let k1 = f(w);
    let k2 = f(add(w, k1, ts / 2.0));
    let k3 = f(add(w, k2, ts / 2.0));
    let k4 = f(add(w, k3, ts));
    [
        w[0] + ts / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        w[1] + ts / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
    ]
}

pub fn wheels_f64<S: Scalar>(w: Wheels<S>) -> [f64; 2] {
    [w.right.to_f64(), w.left.to_f64()]
}

pub fn wheels_from<S: Scalar>(v: [f64; 2]) -> Wheels<S> {
    Wheels::new(S::from_f64(v[0]), S::from_f64(v[1]))
}

/// The record every velocity law must return on a rejected input, with d̂ = `d_hat`.
pub fn safe<S: Scalar>(d_hat: Wheels<S>) -> StepRecord<S> {
    StepRecord {
        torque: Wheels::splat(S::ZERO),
        torque_unsat: Wheels::splat(S::ZERO),
        s: Wheels::splat(S::ZERO),
        d_hat,
        saturated: Wheels::splat(false),
    }
}
