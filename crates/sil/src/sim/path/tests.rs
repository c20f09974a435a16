//! Every path kind: its derivatives against numerical differentiation, and its pose
//! consistent with unicycle kinematics (ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω).

use super::*;
use crate::scenario::{PathKind, ReferenceSection, Segment};

fn section(kind: PathKind) -> ReferenceSection {
    ReferenceSection {
        kind,
        ..ReferenceSection::default()
    }
}

fn lemniscate() -> ReferenceSection {
    ReferenceSection {
        size: 1.5,
        rate: -0.3,
        ..section(PathKind::Lemniscate)
    }
}

fn course() -> ReferenceSection {
    ReferenceSection {
        start: [1.0, -1.0, 0.3],
        speed: 0.6,
        accel: 0.4,
        segments: vec![
            Segment {
                line: Some(2.0),
                radius: None,
                angle: None,
            },
            Segment {
                line: None,
                radius: Some(0.8),
                angle: Some(3.0),
            },
            Segment {
                line: None,
                radius: Some(1.2),
                angle: Some(-2.0),
            },
            Segment {
                line: Some(1.0),
                radius: None,
                angle: None,
            },
        ],
        ..section(PathKind::Segments)
    }
}

fn waypoints() -> ReferenceSection {
    ReferenceSection {
        points: vec![[0.0, 0.0], [2.0, 0.5], [3.0, 2.0], [1.5, 3.5], [-0.5, 2.5]],
        speed: 0.7,
        accel: 0.5,
        lateral_accel: 0.4,
        ..section(PathKind::Waypoints)
    }
}

/// The share of sample times at which every derivative agrees with a central difference
/// (relative tolerance `tol`, absolute floor 1e-6), over [0, end].
fn consistent_share(p: &Trajectory, end: f64, tol: f64) -> f64 {
    let h = 1e-5;
    let n = 400;
    let mut good = 0;
    for i in 0..n {
        let t = end * (i as f64 + 0.37) / n as f64;
        let (a, b, c) = (p.at(t - h), p.at(t + h), p.at(t));
        let d = |f: fn(&ReferencePoint) -> f64| (f(&b) - f(&a)) / (2.0 * h);
        let pairs = [
            (d(|r| r.x), c.v * libm::cos(c.theta)),
            (d(|r| r.y), c.v * libm::sin(c.theta)),
            (d(|r| r.theta), c.omega),
            (d(|r| r.v), c.v_dot),
            (d(|r| r.omega), c.omega_dot),
        ];
        if pairs
            .iter()
            .all(|(num, exact)| (num - exact).abs() <= tol * exact.abs().max(1.0) + 1e-6)
        {
            good += 1;
        }
    }
    f64::from(good) / n as f64
}

#[test]
fn analytic_paths_are_consistent_everywhere() {
    for s in [section(PathKind::Circle), lemniscate()] {
        let p = Trajectory::new(&s, None).unwrap();
        assert_eq!(consistent_share(&p, 60.0, 1e-5), 1.0, "{:?}", s.kind);
    }
}

#[test]
fn courses_and_splines_are_consistent_between_their_breakpoints() {
    // Line–arc joints and the profile's grid are where ω and the accelerations jump:
    // a central difference across one of them is off, so a few samples may be.
    for s in [course(), waypoints()] {
        let p = Trajectory::new(&s, None).unwrap();
        let end = p.duration_s().unwrap();
        let share = consistent_share(&p, end, 1e-3);
        assert!(share >= 0.97, "{:?}: {share}", s.kind);
    }
}

#[test]
fn the_lemniscate_heading_is_continuous_and_starts_at_a_quarter_turn() {
    let p = Trajectory::new(&lemniscate(), None).unwrap();
    let mut prev = p.at(0.0).theta;
    // Ω < 0 traces it backwards: the tangent at t = 0 points to (−1, −1).
    assert!(
        (prev + 3.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-12,
        "{prev}"
    );
    for k in 1..100_000 {
        let th = p.at(k as f64 * 1e-3).theta;
        assert!((th - prev).abs() < 0.01, "jump at k = {k}: {prev} → {th}");
        prev = th;
    }
}

#[test]
fn a_course_starts_and_ends_at_rest_with_the_pose_continuous() {
    let s = course();
    let p = Trajectory::new(&s, None).unwrap();
    let end = p.duration_s().unwrap();
    let (a, b) = (p.at(0.0), p.at(end + 1.0));
    assert_eq!((a.x, a.y, a.theta), (1.0, -1.0, 0.3));
    assert_eq!((a.v, b.v, b.omega), (0.0, 0.0, 0.0));
    // Total turn: 3 − 2 = 1 rad.
    assert!((b.theta - 1.3).abs() < 1e-12, "{}", b.theta);
    let top = (0..1000)
        .map(|i| p.at(end * f64::from(i) / 1000.0).v)
        .fold(0.0, f64::max);
    assert!((top - 0.6).abs() < 1e-9, "cruise {top}");
}

#[test]
fn a_spline_passes_its_points_within_its_limits() {
    let s = waypoints();
    let p = Trajectory::new(&s, None).unwrap();
    let end = p.duration_s().unwrap();
    let mut nearest = vec![f64::INFINITY; s.points.len()];
    for i in 0..=20_000 {
        let r = p.at(end * f64::from(i) / 20_000.0);
        assert!(r.v <= 0.7 + 1e-9 && r.v_dot.abs() <= 0.5 + 1e-9, "{r:?}");
        // The limit holds at the profile's grid points; between them κ moves a little.
        assert!(r.v * r.omega.abs() <= 0.4 * 1.02, "lateral {r:?}");
        for (d, q) in nearest.iter_mut().zip(&s.points) {
            *d = d.min(libm::hypot(r.x - q[0], r.y - q[1]));
        }
    }
    assert!(nearest.iter().all(|&d| d < 2e-3), "{nearest:?}");
}

fn write_table(name: &str, body: &str) -> std::path::PathBuf {
    let dir = crate::test_util::scratch_dir(name);
    let file = dir.join("path.csv");
    std::fs::write(&file, body).unwrap();
    file
}

#[test]
fn a_table_of_the_lemniscate_reproduces_it() {
    let l = Trajectory::new(&lemniscate(), None).unwrap();
    let mut body = String::from("t,x,y,theta,v,omega\n");
    for k in 0..=4000 {
        let t = f64::from(k) * 0.01;
        let r = l.at(t);
        body.push_str(&format!(
            "{t},{},{},{},{},{}\n",
            r.x, r.y, r.theta, r.v, r.omega
        ));
    }
    let file = write_table("path-table", &body);
    let s = ReferenceSection {
        file: Some(file),
        ..section(PathKind::Csv)
    };
    let p = Trajectory::new(&s, None).unwrap();
    for k in 0..3900 {
        let t = f64::from(k) * 0.0101;
        let (a, b) = (p.at(t), l.at(t));
        assert!(libm::hypot(a.x - b.x, a.y - b.y) < 1e-4, "t = {t}");
        assert!(
            (a.v_dot - b.v_dot).abs() < 1e-3,
            "t = {t}: {} vs {}",
            a.v_dot,
            b.v_dot
        );
    }
}

#[test]
fn bad_tables_are_named_with_their_line() {
    let cases = [
        ("t,x,y,theta,v\n0,0,0,0,0\n", "no column `omega`"),
        (
            "t,x,y,theta,v,omega\n0,0,0,0,0,0\n1,0,0,0,0,0\n1,0,0,0,0,0\n",
            "line 4: t = 1 s does not increase",
        ),
        (
            "t,x,y,theta,v,omega\n0,0,0,0,0,0\n1,x,0,0,0,0\n",
            "line 3: `x` = `x` is not a finite number",
        ),
        (
            "t,x,y,theta,v,omega\n0,0,0,0,1,0\n1,0,3,0,1,0\n",
            "line 3: x, y moved",
        ),
        (
            "t,x,y,theta,v,omega\n0,0,0,0,0,0\n",
            "needs at least two rows",
        ),
    ];
    for (i, (body, want)) in cases.iter().enumerate() {
        let file = write_table(&format!("path-bad-{i}"), body);
        let s = ReferenceSection {
            file: Some(file),
            ..section(PathKind::Csv)
        };
        let e = Trajectory::new(&s, None).unwrap_err();
        assert_eq!(e.path, "reference.file");
        assert!(e.message.contains(want), "{want}: {e}");
    }
}

#[test]
fn reference_circle_matches_spec_4() {
    let r = ReferenceSection::default();
    let at = |s: &ReferenceSection, t| Trajectory::new(s, None).unwrap().at(t);
    let p0 = at(&r, 0.0);
    assert_eq!((p0.x, p0.y, p0.v, p0.omega), (4.0, 2.0, 0.8, 0.4));
    assert_eq!(p0.theta, std::f64::consts::FRAC_PI_2);
    // A quarter turn later (Ω t = π/2): the top of the circle, heading −x.
    let q = at(&r, std::f64::consts::FRAC_PI_2 / 0.4);
    assert!((q.x - 2.0).abs() < 1e-12 && (q.y - 4.0).abs() < 1e-12);
    assert!((q.theta - std::f64::consts::PI).abs() < 1e-12);
    // Clockwise: the tangent at (4, 2) points to −y, and the speed stays positive.
    let cw = at(
        &ReferenceSection {
            angular_rate: -0.4,
            ..r.clone()
        },
        0.0,
    );
    assert_eq!((cw.theta, cw.v), (-std::f64::consts::FRAC_PI_2, 0.8));
}

#[test]
fn a_sampled_path_gives_the_paths_bits_at_every_time() {
    let period_s = 1e-3;
    for s in [section(PathKind::Circle), lemniscate()] {
        let path = Trajectory::new(&s, None).unwrap();
        let sampled = path.sampled(period_s, 500);
        // The stored times, times past the samples, between them and before the start.
        let times = (0..600).map(|k| k as f64 * period_s).chain([
            0.25e-3,
            0.1 + 1e-12,
            -1e-3,
            -0.0,
            f64::NAN,
        ]);
        for t in times {
            let (a, b) = (path.at(t), sampled.at(t));
            let bits = |p: ReferencePoint| {
                [p.x, p.y, p.theta, p.v, p.omega, p.v_dot, p.omega_dot].map(f64::to_bits)
            };
            assert_eq!(bits(a), bits(b), "{:?} at t = {t}", s.kind);
        }
        assert_eq!(format!("{sampled:?}"), format!("{path:?}"));
        assert_eq!(sampled.duration_s(), path.duration_s());
        // Sampling a sampled path samples the path itself again.
        assert_eq!(
            format!("{:?}", sampled.sampled(period_s, 10)),
            format!("{path:?}")
        );
    }
}

#[test]
fn at_period_gives_the_points_of_at_and_their_f32_view() {
    let period_s = 1e-3;
    let path = Trajectory::new(&lemniscate(), None).unwrap();
    let sampled = path.sampled(period_s, 500);
    let bits = |p: ReferencePoint| {
        [p.x, p.y, p.theta, p.v, p.omega, p.v_dot, p.omega_dot].map(f64::to_bits)
    };
    // Stored samples, samples past the table, and another period (never the table's).
    for (k, period) in (0..600)
        .map(|k| (k, period_s))
        .chain([(7, 2e-3), (3, 0.5e-3)])
    {
        let want = path.at(k as f64 * period);
        for p in [&path, &sampled] {
            let (point, state) = p.at_period(k, period);
            assert_eq!(bits(point), bits(want), "k = {k}, T_s = {period}");
            assert_eq!(state, reference_state(&want), "k = {k}, T_s = {period}");
        }
    }
    // The reduced heading: 400 rad is 400 − 64·2π ≈ −2.12 rad.
    let theta = 400.0 - 64.0 * std::f64::consts::TAU;
    assert_eq!(heading_f32(400.0).to_bits(), f32_of(theta).to_bits());
}
