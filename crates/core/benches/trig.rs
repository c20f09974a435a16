//! The outer loop's sin/cos (`ndo_smc::trig::sin_cos`) against libm's `sincosf`, over
//! 256 headings spread across [−π, π) (the range the outer loop sees).
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

fn angles() -> Vec<f32> {
    (0..256u16)
        .map(|i| -core::f32::consts::PI + f32::from(i) * (core::f32::consts::TAU / 256.0))
        .collect()
}

fn sum_over(angles: &[f32], f: impl Fn(f32) -> (f32, f32)) -> f32 {
    angles.iter().fold(0.0, |acc, &x| {
        let (s, c) = f(black_box(x));
        acc + s + c
    })
}

fn benches(c: &mut Criterion) {
    let xs = angles();
    c.bench_function("sin_cos_256_polynomial", |b| {
        b.iter(|| sum_over(black_box(&xs), ndo_smc::trig::sin_cos))
    });
    c.bench_function("sin_cos_256_libm", |b| {
        b.iter(|| sum_over(black_box(&xs), libm::sincosf))
    });
}

criterion_group!(trig, benches);
criterion_main!(trig);
