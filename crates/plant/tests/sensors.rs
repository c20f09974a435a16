//! Sensors: ideal reading, encoder quantisation and lag, white speed noise.

use ndo_smc_plant::{
    EncoderConfig, Plant, PlantConfig, RobotConfig, RobotState, SensorConfig, SpeedNoiseConfig,
    SpeedNoiseTable, TerrainConfig,
};
use std::f64::consts::TAU;

const T_S: f64 = 1e-3;

fn config(sensor: SensorConfig) -> PlantConfig {
    PlantConfig {
        robot: RobotConfig {
            viscous_friction: 0.0,
            ..RobotConfig::default()
        },
        terrain: TerrainConfig::none(),
        sensor,
        ..PlantConfig::default()
    }
}

fn moving(w: [f64; 2]) -> RobotState {
    RobotState {
        w,
        ..RobotState::default()
    }
}

#[test]
fn ideal_sensor_reads_the_true_speed() {
    let mut plant = Plant::new(&PlantConfig::default(), T_S, 100, moving([3.0, -2.0])).unwrap();
    for _ in 0..100 {
        assert_eq!(plant.measure(), plant.state().w);
        plant.step([0.5, 0.2]);
    }
}

#[test]
fn encoder_reads_count_differences_per_period() {
    let cpr = 2048;
    let sensor = SensorConfig {
        encoder: Some(EncoderConfig {
            edge_error: 0.0,
            ..EncoderConfig::new(cpr)
        }),
        speed_noise: None,
    };
    let w = [10.0, 3.3];
    let mut plant = Plant::new(&config(sensor), T_S, 1000, moving(w)).unwrap();
    // No earlier count in the first period.
    assert_eq!(plant.measure(), [0.0, 0.0]);
    let quantum = TAU / (f64::from(cpr) * T_S);
    let mut sum = [0.0; 2];
    for k in 0..1000 {
        plant.step([0.0, 0.0]);
        let m = plant.measure();
        assert_eq!(m, plant.measure(), "repeated reads differ");
        for i in 0..2 {
            // Each reading is a whole number of counts, within one count of the truth.
            let counts = m[i] / quantum;
            assert!((counts - counts.round()).abs() < 1e-6, "k {k}: {counts}");
            assert!((m[i] - w[i]).abs() <= quantum + 1e-9, "k {k}: {m:?}");
            sum[i] += m[i] * T_S;
        }
    }
    // Count differences telescope: their sum is the travelled angle to one count.
    let angles = plant.wheel_angles();
    for i in 0..2 {
        assert!((angles[i] - w[i]).abs() < 1e-9, "angle {}", angles[i]);
        assert!(
            (sum[i] - angles[i]).abs() <= TAU / f64::from(cpr),
            "{sum:?}"
        );
    }
}

#[test]
fn white_speed_noise_has_its_standard_deviation_and_its_own_seed() {
    let noisy = |seed| SensorConfig {
        encoder: None,
        speed_noise: Some(SpeedNoiseConfig {
            std_dev: 0.005,
            seed,
        }),
    };
    let steps = 100_000;
    let mut plant = Plant::new(&config(noisy(1)), T_S, steps, moving([4.0, 4.0])).unwrap();
    let mut other = Plant::new(&config(noisy(2)), T_S, steps, moving([4.0, 4.0])).unwrap();
    let (mut sum, mut sum_sq, mut lag1) = (0.0, 0.0, 0.0);
    let mut previous = 0.0;
    for _ in 0..steps {
        let e = plant.measure()[0] - plant.state().w[0];
        assert_eq!(plant.measure()[0] - plant.state().w[0], e);
        assert_ne!(other.measure()[0] - other.state().w[0], e);
        sum += e;
        sum_sq += e * e;
        lag1 += e * previous;
        previous = e;
        plant.step([0.0, 0.0]);
        other.step([0.0, 0.0]);
    }
    let n = steps as f64;
    let std = (sum_sq / n - (sum / n).powi(2)).sqrt();
    assert!((std - 0.005).abs() < 0.0001, "std {std}");
    assert!((sum / n).abs() < 0.0001);
    // White: no correlation between consecutive periods.
    assert!((lag1 / n / (std * std)).abs() < 0.02);
    // The terrain and the robot's motion do not depend on the sensor noise.
    assert_eq!(plant.state(), other.state());
}

#[test]
fn a_bad_edge_error_or_timer_is_refused_by_name() {
    let with = |encoder: EncoderConfig| {
        let sensor = SensorConfig {
            encoder: Some(encoder),
            speed_noise: None,
        };
        Plant::new(&config(sensor), T_S, 10, moving([0.0; 2]))
            .err()
            .map(|e| e.to_string())
    };
    let base = EncoderConfig::new(1440);
    for (bad, field) in [
        (0.26, "sensor.encoder.edge_error"),
        (-0.01, "sensor.encoder.edge_error"),
        (f64::NAN, "sensor.encoder.edge_error"),
    ] {
        let e = with(EncoderConfig {
            edge_error: bad,
            ..base.clone()
        });
        assert!(
            e.as_deref().is_some_and(|e| e.contains(field)),
            "{bad}: {e:?}"
        );
    }
    let e = with(EncoderConfig {
        timer_hz: 0,
        ..base.clone()
    });
    assert!(
        e.as_deref()
            .is_some_and(|e| e.contains("sensor.encoder.timer_hz")),
        "{e:?}"
    );
    assert_eq!(with(base), None);
}

#[test]
fn edge_times_follow_the_wheel_within_a_tick() {
    // 10 rad/s on 1440 counts: 2.29 counts per period, edges 436.3 µs apart.
    let cpr = 1440;
    let sensor = SensorConfig {
        encoder: Some(EncoderConfig {
            edge_error: 0.0,
            ..EncoderConfig::new(cpr)
        }),
        speed_noise: None,
    };
    let w = 10.0;
    let mut plant = Plant::new(&config(sensor), T_S, 200, moving([w, -w])).unwrap();
    let per_count = TAU / f64::from(cpr) / w * 1e6; // ticks
    for k in 0..200 {
        let capture = plant.encoder_edge_times().unwrap();
        assert_eq!(capture.now, (k * 1000) as u32);
        let counts = plant.encoder_counts().unwrap();
        if k > 2 {
            // The right wheel's last edge is that of its count: at count · per_count.
            let expected = f64::from(counts[0]) * per_count;
            let got = f64::from(capture.last_edge[0]);
            assert!((got - expected).abs() <= 1.0, "k {k}: {got} vs {expected}");
            // The left wheel runs backwards: its last edge is out of count + 1.
            let back = -(f64::from(counts[1].cast_signed()) + 1.0) * per_count;
            let got = f64::from(capture.last_edge[1]);
            assert!((got - back).abs() <= 1.0, "k {k}: {got} vs {back}");
        }
        plant.step([0.0, 0.0]);
    }
}

/// The readings of `periods` periods of a plant with white speed noise `noise`, reading
/// it from `table` when given one (`used`: whether the plant took the table).
fn noisy_readings(
    noise: &SpeedNoiseConfig,
    table: Option<&SpeedNoiseTable>,
    used: bool,
    periods: usize,
) -> Vec<[u64; 2]> {
    let sensor = SensorConfig {
        encoder: None,
        speed_noise: Some(noise.clone()),
    };
    let mut plant = Plant::new(&config(sensor), T_S, periods, moving([4.0, -1.0])).unwrap();
    if let Some(t) = table {
        assert_eq!(plant.use_speed_noise_table(t), used);
    }
    (0..periods)
        .map(|_| {
            let w = plant.measure().map(f64::to_bits);
            plant.step([0.3, -0.2]);
            w
        })
        .collect()
}

#[test]
fn a_speed_noise_table_gives_the_drawn_noise_bit_for_bit() {
    let noise = SpeedNoiseConfig {
        std_dev: 0.05,
        seed: 11,
    };
    let drawn = noisy_readings(&noise, None, false, 300);
    // Shorter than the run: the stream goes on after the table.
    let table = SpeedNoiseTable::new(&noise, 120);
    assert_eq!(table.len(), 120);
    assert_eq!(noisy_readings(&noise, Some(&table), true, 300), drawn);
    // A table of another stream is not read.
    let other = SpeedNoiseConfig { seed: 12, ..noise };
    let foreign = SpeedNoiseTable::new(&other, 300);
    assert_eq!(noisy_readings(&noise, Some(&foreign), false, 300), drawn);
    assert_ne!(noisy_readings(&other, None, false, 300), drawn);
}
