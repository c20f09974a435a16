//! One closed-loop period (Kanayama outer loop + SMC-NDO + RK4 plant + trace row) and
//! whole reference runs.
#![allow(missing_docs)]

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::scenario::Scenario;
use ndo_smc_sil::sim::closed_loop::{LoopRun, simulate};
use ndo_smc_sil::verdict::metrics::{Metrics, MetricsConfig};
use std::hint::black_box;

/// Periods per measured batch: enough that the fresh-run setup is outside the timing.
const BATCH: u64 = 1000;

fn plan(controllers: &[Controller]) -> Plan {
    let scenario = Scenario::reference().expect("reference scenario is valid");
    Plan::new(&scenario, &["paper-figures".to_string()], controllers).expect("valid selection")
}

/// The reference scenario with its circle replaced by the path of `reference` (TOML).
fn plan_on(reference: &str) -> Plan {
    let scenario = Scenario::from_toml_str(&format!(
        "presets = [\"paper-figures\"]\ncontrollers = [\"smc_ndo\"]\n[reference]\n{reference}"
    ))
    .expect("valid scenario");
    Plan::new(&scenario, &[], &[]).expect("valid selection")
}

fn closed_loop_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed_loop_step");
    group.throughput(Throughput::Elements(BATCH));
    for (name, plan) in [
        ("smc_ndo_f32_x1000", plan(&[Controller::SmcNdo])),
        (
            "smc_ndo_f32_lemniscate_x1000",
            plan_on("kind = \"lemniscate\"\n"),
        ),
        (
            "smc_ndo_f32_waypoints_x1000",
            plan_on(
                "kind = \"waypoints\"\npoints = [[0.5, 0.5], [2.0, 1.0], [3.5, 2.5], [2.0, 3.5], [0.5, 2.5]]\n",
            ),
        ),
    ] {
        let preset = &plan.presets[0];
        let factory = preset.laws[0].1;
        group.bench_function(name, |b| {
            b.iter_batched(
                || {
                    (
                        LoopRun::new(&preset.setup, true).expect("valid setup"),
                        factory.instantiate(),
                    )
                },
                |(mut run, mut law)| {
                    for _ in 0..BATCH {
                        black_box(run.step(law.as_mut()));
                    }
                    run
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

fn reference_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("reference_run");
    group.sample_size(10);
    let one = plan(&[Controller::SmcNdo]);
    let preset = &one.presets[0];
    group.bench_function("smc_ndo_40s", |b| {
        b.iter(|| {
            simulate(&preset.setup, preset.laws[0].1.instantiate().as_mut(), true)
                .expect("valid setup")
        })
    });
    let scenario = Scenario::reference().expect("reference scenario is valid");
    let all = Plan::new(&scenario, &[], &[]).expect("valid selection");
    group.bench_function("all_10_runs_parallel", |b| {
        b.iter(|| all.run_parallel().expect("valid setup"))
    });
    group.bench_function("all_10_runs_sequential", |b| {
        b.iter(|| all.run_sequential().expect("valid setup"))
    });
    group.finish();
}

fn metrics(c: &mut Criterion) {
    let one = plan(&[Controller::SmcNdo]);
    let preset = &one.presets[0];
    let trace = simulate(&preset.setup, preset.laws[0].1.instantiate().as_mut(), true)
        .expect("valid setup");
    let cfg = MetricsConfig::default();
    let mut group = c.benchmark_group("metrics");
    group.sample_size(20);
    group.bench_function("all_of_spec_5_on_a_40s_run", |b| {
        b.iter(|| Metrics::compute(black_box(&trace), &cfg).expect("long enough"))
    });
    group.finish();
}

criterion_group!(benches, closed_loop_step, reference_runs, metrics);
criterion_main!(benches);
