//! One plant step of the reference scenario: region lookup, noise lookup, RK4 (4 stages).
#![allow(missing_docs)] // `criterion_group!` generates an undocumented function

use criterion::{BatchSize, Criterion, Throughput, black_box, criterion_group, criterion_main};
use ndo_smc_plant::{Plant, PlantConfig, RobotState, TerrainNoise};
use std::f64::consts::FRAC_PI_2;

const STEPS: usize = 1000;

fn reference_plant() -> Plant {
    let initial = RobotState {
        x: 4.0,
        y: 2.0,
        theta: FRAC_PI_2,
        w: [16.0, 16.0],
    };
    match Plant::new(&PlantConfig::default(), 1e-3, STEPS, initial) {
        Ok(plant) => plant,
        Err(e) => panic!("reference config rejected: {e}"),
    }
}

fn plant_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("plant");
    group.throughput(Throughput::Elements(STEPS as u64));
    let fresh = reference_plant();
    group.bench_function("step_x1000", |b| {
        b.iter_batched_ref(
            || fresh.clone(),
            |plant| {
                for _ in 0..STEPS {
                    black_box(plant.step(black_box([1.2, 0.9])));
                }
            },
            BatchSize::SmallInput,
        )
    });
    group.finish();

    let mut noise = TerrainNoise::new(20_250_930, 1e-3);
    c.bench_function("terrain_noise_next", |b| b.iter(|| black_box(noise.next())));
}

criterion_group!(benches, plant_step);
criterion_main!(benches);
