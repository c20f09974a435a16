//! Spec §3 test vectors for the terrain noise, and its stationary statistics.

use ndo_smc_plant::{NoiseTable, REFERENCE_SEED, SplitMix64, TerrainNoise};

#[test]
fn splitmix64_matches_the_spec_vectors() {
    let mut rng = SplitMix64::new(REFERENCE_SEED);
    assert_eq!(rng.next_u64(), 0xfe04c17d365f2adf);
    assert_eq!(rng.next_u64(), 0xcb07fb3470ac7fc0);
    assert_eq!(rng.next_u64(), 0x1844a53765b2f084);
}

#[test]
fn uniforms_match_the_spec_vectors() {
    let mut rng = SplitMix64::new(REFERENCE_SEED);
    assert_eq!(rng.uniform(), 0.992260068005973);
    assert_eq!(rng.uniform(), 0.7930905344989458);
}

#[test]
fn uniform_is_in_the_half_open_unit_interval() {
    // Largest output maps to exactly 1, never above; smallest never to 0.
    let top = ((u64::MAX >> 11) + 1) as f64 / 9_007_199_254_740_992.0;
    assert_eq!(top, 1.0);
    let mut rng = SplitMix64::new(7);
    for _ in 0..100_000 {
        let u = rng.uniform();
        assert!(u > 0.0 && u <= 1.0, "{u}");
    }
}

fn close(actual: [f64; 2], expected: [f64; 2]) {
    for i in 0..2 {
        assert!(
            (actual[i] - expected[i]).abs() <= 1e-12,
            "wheel {i}: {} vs {}",
            actual[i],
            expected[i]
        );
    }
}

#[test]
fn noise_matches_the_spec_vectors_at_1khz() {
    let table = NoiseTable::new(REFERENCE_SEED, 1e-3, 2000);
    let n = table.samples();
    close(n[0], [4.733257378815389e-05, -1.7053019966844853e-04]);
    close(n[999], [0.0458408105457122, -1.240397519655846]);
    close(n[1999], [0.16213437710163148, -0.7601250652008522]);
}

#[test]
fn first_sample_is_the_first_normal_pair_through_both_sections() {
    // Derived by hand from the spec: x1 = (1−α)Gg, x2 = (1−α)x1 from zero states.
    let mut rng = SplitMix64::new(REFERENCE_SEED);
    let g = rng.normal_pair();
    let mut noise = TerrainNoise::new(REFERENCE_SEED, 1e-3);
    let (a, gain) = (noise.alpha(), noise.gain());
    let n = noise.next();
    for i in 0..2 {
        let expected = (1.0 - a) * ((1.0 - a) * gain * g[i]);
        assert!((n[i] - expected).abs() <= 1e-18, "{} vs {expected}", n[i]);
    }
}

#[test]
fn gain_gives_unit_stationary_variance_by_lyapunov_iteration() {
    // Independent of G's closed form: iterate P ← A P Aᵀ + B Bᵀ for the cascade
    // x1' = αx1 + (1−α)Gg, x2' = αx2 + (1−α)x1' until it converges.
    for period in [1e-3, 5e-3, 2e-2] {
        let noise = TerrainNoise::new(0, period);
        let (a, g) = (noise.alpha(), noise.gain());
        let (a11, a21, a22) = (a, (1.0 - a) * a, a);
        let (b1, b2) = ((1.0 - a) * g, (1.0 - a) * (1.0 - a) * g);
        let (mut p11, mut p12, mut p22) = (0.0_f64, 0.0_f64, 0.0_f64);
        for _ in 0..200_000 {
            let n11 = a11 * a11 * p11 + b1 * b1;
            let n12 = a11 * (a21 * p11 + a22 * p12) + b1 * b2;
            let n22 = a21 * a21 * p11 + 2.0 * a21 * a22 * p12 + a22 * a22 * p22 + b2 * b2;
            (p11, p12, p22) = (n11, n12, n22);
        }
        assert!((p22 - 1.0).abs() < 1e-9, "T_s = {period}: Var(x2) = {p22}");
    }
}

#[test]
fn long_run_variance_is_close_to_one_and_mean_close_to_zero() {
    // 2·10⁶ samples at 1 kHz: correlation time ≈ 0.25 s, so ~8000 independent
    // samples per wheel and a standard error of the variance of ≈ 2 %.
    let steps = 2_000_000;
    let mut noise = TerrainNoise::new(12345, 1e-3);
    let warmup = 5_000;
    let (mut sum, mut sum_sq) = ([0.0; 2], [0.0; 2]);
    for k in 0..steps + warmup {
        let n = noise.next();
        if k < warmup {
            continue;
        }
        for i in 0..2 {
            sum[i] += n[i];
            sum_sq[i] += n[i] * n[i];
        }
    }
    for i in 0..2 {
        let mean = sum[i] / steps as f64;
        let var = sum_sq[i] / steps as f64 - mean * mean;
        assert!(mean.abs() < 0.05, "wheel {i}: mean {mean}");
        assert!((var - 1.0).abs() < 0.08, "wheel {i}: variance {var}");
    }
}

#[test]
fn precomputed_table_continues_the_same_stream() {
    let table = NoiseTable::new(99, 1e-3, 10);
    let long = NoiseTable::new(99, 1e-3, 20);
    assert_eq!(table.samples(), &long.samples()[..10]);
    assert_ne!(table.samples()[9], long.samples()[10]);
}

/// A run far longer than any table (here 2⁶² periods) gets the capped table, not an
/// allocation failure, and a plant past the table's end continues the same stream:
/// the 10 steps after a 5-sample table equal those of a 15-sample one.
#[test]
fn a_huge_run_gets_a_capped_table_and_the_stream_goes_on() {
    let huge = NoiseTable::new(7, 1e-3, 1 << 62);
    assert_eq!(huge.len(), ndo_smc_plant::MAX_PRECOMPUTED);
    let full = NoiseTable::new(7, 1e-3, MAX_PRECOMPUTED_TEST_PREFIX);
    assert_eq!(
        &huge.samples()[..MAX_PRECOMPUTED_TEST_PREFIX],
        full.samples()
    );

    let config = ndo_smc_plant::PlantConfig::default();
    let x0 = ndo_smc_plant::RobotState {
        x: 4.0,
        y: 2.0,
        theta: core::f64::consts::FRAC_PI_2,
        w: [0.0; 2],
    };
    let run = |table: NoiseTable| {
        let mut plant = ndo_smc_plant::Plant::with_noise(&config, 1e-3, table, x0).unwrap();
        for _ in 0..15 {
            plant.step([1.0, 0.5]);
        }
        *plant.state()
    };
    assert_eq!(
        run(NoiseTable::new(7, 1e-3, 5)),
        run(NoiseTable::new(7, 1e-3, 15))
    );
    // The noise does move the state within 15 steps: another seed ends elsewhere.
    assert_ne!(
        run(NoiseTable::new(7, 1e-3, 15)),
        run(NoiseTable::new(8, 1e-3, 15))
    );
}

/// Samples compared against a plain table in the test above.
const MAX_PRECOMPUTED_TEST_PREFIX: usize = 1000;

#[test]
fn seeds_give_different_streams() {
    let a = NoiseTable::new(1, 1e-3, 100);
    let b = NoiseTable::new(2, 1e-3, 100);
    assert_ne!(a.samples()[99], b.samples()[99]);
}

/// Seeking gives the stream's later outputs: advancing by n, then drawing, is drawing
/// n + 1 times, for every n up to 200 and for a far position.
#[test]
fn splitmix_advance_seeks_the_stream() {
    let mut stream = SplitMix64::new(0xDEAD_BEEF);
    let outputs: Vec<u64> = (0..201).map(|_| stream.next_u64()).collect();
    for (n, want) in outputs.iter().enumerate() {
        let mut g = SplitMix64::new(0xDEAD_BEEF);
        g.advance(n as u64);
        assert_eq!(g.next_u64(), *want, "after {n}");
    }
    let mut far = SplitMix64::new(7);
    far.advance(1 << 40);
    let mut near = SplitMix64::new(7);
    near.advance(1 << 39);
    near.advance(1 << 39);
    assert_eq!(far.next_u64(), near.next_u64());
    assert_ne!(far.next_u64(), SplitMix64::new(7).next_u64());
}
