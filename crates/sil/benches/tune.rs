//! One evaluation of `ndo-smc-sil tune`: one 40 s run of one controller on one ensemble
//! member, scored, no outputs written, the member built from its draw first (as every
//! evaluation builds it); and its two parts (the run, the metrics).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::scenario::{Scenario, TuneSection};
use ndo_smc_sil::sim::closed_loop::simulate;
use ndo_smc_sil::tune::ensemble::Ensemble;
use ndo_smc_sil::verdict::metrics::Metrics;
use std::hint::black_box;

fn evaluation(c: &mut Criterion) {
    let scenario = Scenario::reference().expect("reference scenario is valid");
    // The default [tune]: noise σ = 0.005 rad/s, drawn mass and inertia, the circle.
    let section = TuneSection::default();
    let ensemble = Ensemble::new(&scenario, &section).expect("valid ensemble");
    let member = ensemble.member(0).expect("the ensemble has members");
    let mut group = c.benchmark_group("tune_evaluation");
    group.sample_size(20);
    for controller in [Controller::SmcNdo, Controller::Smc, Controller::Pid] {
        let law = ensemble.scenario_law(controller);
        group.bench_function(format!("{controller}_40s_scored"), |b| {
            b.iter(|| {
                ensemble
                    .evaluate(black_box(0), controller, &law)
                    .expect("runs")
            })
        });
    }
    let law = ensemble.scenario_law(Controller::SmcNdo);
    let factory = Plan::factory(&scenario, &member.model, &law).expect("valid gains");
    group.bench_function("smc_ndo_40s_run_only", |b| {
        b.iter(|| simulate(&member.setup, factory.instantiate().as_mut(), true).expect("runs"))
    });
    // The same member without the wheel-speed noise: what drawing it costs.
    let mut quiet = member.setup.clone();
    quiet.plant.sensor.speed_noise = None;
    group.bench_function("smc_ndo_40s_run_only_no_speed_noise", |b| {
        b.iter(|| simulate(&quiet, factory.instantiate().as_mut(), true).expect("runs"))
    });
    let trace = simulate(&member.setup, factory.instantiate().as_mut(), true).expect("runs");
    group.bench_function("smc_ndo_40s_metrics_only", |b| {
        b.iter(|| Metrics::compute(black_box(&trace), &ensemble.metrics).expect("long enough"))
    });
    group.finish();
}

criterion_group!(benches, evaluation);
criterion_main!(benches);
