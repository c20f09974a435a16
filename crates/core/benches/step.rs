//! One two-wheel SMC-NDO step (f32 and I16F16), one outer-loop step and one two-wheel
//! speed-estimator step (the recommended observer on a 4096-count encoder).
#![allow(missing_docs)]

use std::hint::black_box;

#[path = "../tests/common/fixtures.rs"]
mod fixtures;

use criterion::{Criterion, criterion_group, criterion_main};
use ndo_smc::{
    EstimatorParams, KanayamaGains, NominalModel, ObserverGains, OuterLoop, RobotParams, Scalar,
    SmcConfig, SmcGains, SmcState, SpeedEstimator, Wheels,
};

fn smc_ndo_step<S: Scalar>(c: &mut Criterion, name: &str) {
    let model = NominalModel::new(&RobotParams::paper_figures()).expect("paper preset is valid");
    let cfg = SmcConfig::<S>::new(
        &model,
        &SmcGains::paper(),
        Some(&ObserverGains::paper()),
        1e-3,
    )
    .expect("paper gains are valid");
    let input = fixtures::nominal::<S>();
    let mut state = SmcState::new(&cfg, input.w);
    c.bench_function(name, |b| {
        b.iter(|| cfg.step(black_box(&mut state), black_box(&input)))
    });
}

fn estimator_step<S: Scalar>(c: &mut Criterion, name: &str) {
    let model = NominalModel::new(&RobotParams::paper_figures()).expect("paper preset is valid");
    let params = EstimatorParams::recommended(4096, 1e-3);
    let est = SpeedEstimator::<S>::new(&model, &params, 1e-3).expect("recommended is valid");
    let mut state = est.reset(Wheels::new(1000u32, 2000));
    let mut counts = Wheels::new(1000u32, 2000);
    let torque = Wheels::new(S::from_f32(0.4), S::from_f32(0.3));
    c.bench_function(name, |b| {
        b.iter(|| {
            // 10 and 9 counts per period: a wheel at 15 rad/s.
            counts = Wheels::new(counts.right.wrapping_add(10), counts.left.wrapping_add(9));
            est.step(black_box(&mut state), black_box(counts), black_box(torque))
        })
    });
}

fn outer_loop_step(c: &mut Criterion) {
    let model = NominalModel::new(&RobotParams::paper_figures()).expect("paper preset is valid");
    let outer = OuterLoop::new(&model, &KanayamaGains::paper()).expect("paper gains are valid");
    let (reference, pose) = (fixtures::reference(), fixtures::pose());
    let w = Wheels::new(16.2, 15.8);
    c.bench_function("outer_loop_step", |b| {
        b.iter(|| outer.step(black_box(&reference), black_box(&pose), black_box(w)))
    });
}

fn benches(c: &mut Criterion) {
    smc_ndo_step::<f32>(c, "smc_ndo_step_f32");
    estimator_step::<f32>(c, "estimator_step_f32");
    #[cfg(feature = "fixed-point")]
    estimator_step::<ndo_smc::I16F16>(c, "estimator_step_i16f16");
    #[cfg(feature = "fixed-point")]
    smc_ndo_step::<ndo_smc::I16F16>(c, "smc_ndo_step_i16f16");
    outer_loop_step(c);
}

criterion_group!(core_steps, benches);
criterion_main!(core_steps);
