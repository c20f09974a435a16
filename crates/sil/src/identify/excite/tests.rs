use super::*;

fn default_profile() -> Profile {
    Profile::excitation(&ExcitationConfig::default()).unwrap()
}

#[test]
fn the_profile_stays_within_the_amplitude_and_ends_at_rest() {
    let c = ExcitationConfig::default();
    let p = default_profile();
    let peak = c.amplitude * c.max_wheel_speed;
    let top = p.w.iter().flatten().fold(0.0_f64, |m, w| m.max(w.abs()));
    assert!(top <= peak + 1e-12 && top > 0.95 * peak, "{top} vs {peak}");
    assert_eq!(p.w.last(), Some(&[0.0, 0.0]));
    assert_eq!(p.duration_s(), c.duration_s);
    assert!(p.t.windows(2).all(|t| t[1] > t[0]));
}

#[test]
fn the_profile_drives_forward_turning_and_each_wheel_alone() {
    let p = default_profile();
    let big = 0.2 * ExcitationConfig::default().amplitude * 16.0;
    let forward =
        p.w.iter()
            .filter(|w| w[0] > big && (w[0] - w[1]).abs() < 1e-9)
            .count();
    let turning =
        p.w.iter()
            .filter(|w| w[0] > big && (w[0] + w[1]).abs() < 1e-9)
            .count();
    let right_alone =
        p.w.iter()
            .filter(|w| w[0].abs() > big && w[1] == 0.0)
            .count();
    let left_alone =
        p.w.iter()
            .filter(|w| w[1].abs() > big && w[0] == 0.0)
            .count();
    let mixed = p
        .w
        .iter()
        .filter(|w| w[0].abs() > big && w[1].abs() > big && (w[0].abs() - w[1].abs()).abs() > 1e-9)
        .count();
    for (what, n) in [
        ("forward", forward),
        ("turning", turning),
        ("right alone", right_alone),
        ("left alone", left_alone),
    ] {
        assert!(n > 200, "{what}: {n} rows");
    }
    // The PRBS has the two wheels at ±0.5 independently: both signs of the product.
    let opposite = p.w.iter().filter(|w| w[0] * w[1] < -big * big).count();
    assert!(opposite > 100 && mixed == 0, "{opposite} {mixed}");
}

#[test]
fn a_longer_profile_stretches_every_part_and_scales_with_the_speed_limit() {
    let base = default_profile();
    let long = Profile::excitation(&ExcitationConfig {
        duration_s: 120.0,
        max_wheel_speed: 32.0,
        ..ExcitationConfig::default()
    })
    .unwrap();
    for t in [0.5, 3.0, 17.0, 33.3, 47.0] {
        let a = base.at(t);
        let b = long.at(2.0 * t);
        assert!(
            (2.0 * a[0] - b[0]).abs() < 0.5 && (2.0 * a[1] - b[1]).abs() < 0.5,
            "{t}: {a:?} {b:?}"
        );
    }
}

#[test]
fn options_out_of_range_are_named() {
    for (config, option) in [
        (
            ExcitationConfig {
                amplitude: 1.5,
                ..ExcitationConfig::default()
            },
            "amplitude",
        ),
        (
            ExcitationConfig {
                max_wheel_speed: 0.0,
                ..ExcitationConfig::default()
            },
            "max-wheel-speed",
        ),
        (
            ExcitationConfig {
                duration_s: 5.0,
                ..ExcitationConfig::default()
            },
            "duration",
        ),
    ] {
        let e = Profile::excitation(&config).unwrap_err().to_string();
        assert!(e.contains(&format!("--{option}")), "{e}");
    }
}

#[test]
fn the_csv_round_trips_and_the_committed_profile_is_the_default_one() {
    let p = default_profile();
    let mut bytes = Vec::new();
    p.write_csv(&mut bytes).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.starts_with("t_s,w_r_rad_s,w_l_rad_s\n"));
    let committed = include_str!("../../../../../scenarios/excitation.csv");
    assert_eq!(
        committed, text,
        "scenarios/excitation.csv is not `ndo-smc-sil excite --write-profile scenarios/excitation.csv`"
    );
    let dir = std::env::temp_dir().join(format!("ndo-smc-excite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("p.csv");
    std::fs::write(&f, &text).unwrap();
    let back = Profile::read(&f).unwrap();
    assert_eq!(back.t.len(), p.t.len());
    for (a, b) in back.w.iter().zip(&p.w) {
        assert!((a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6);
    }
    std::fs::write(&f, "t_s,w_r_rad_s\n0,1\n").unwrap();
    let e = Profile::read(&f).unwrap_err().to_string();
    assert!(e.contains("w_l_rad_s"), "{e}");
}
