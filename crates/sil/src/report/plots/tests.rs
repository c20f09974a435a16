//! Figures from synthetic circle runs: every figure is written, labelled and keeps peaks.

use super::chart::decimal_label;
use super::line::{envelope, range_of};
use super::trajectory::xy_window;
use super::*;
use crate::sim::trace::TraceRow;
use crate::test_util::{scratch_dir, synthetic};

/// The spec's three 120° sectors around (2, 2).
fn sectors() -> FnRegionMap<impl Fn(f64, f64) -> usize> {
    FnRegionMap {
        region: |x: f64, y: f64| {
            let a = (y - 2.0).atan2(x - 2.0).rem_euclid(std::f64::consts::TAU);
            ((a / (std::f64::consts::TAU / 3.0)) as usize).min(2)
        },
        names: vec!["very rough".into(), "slightly rough".into(), "flat".into()],
    }
}

/// A circle run of `secs` at 1 kHz whose radius error is `offset` m, with chatter.
fn circle(offset: f64, chatter: f64, observer: bool, secs: usize) -> Trace {
    let map = sectors();
    synthetic(1e-3, secs * 1000, observer, |k, t| {
        let a = 0.4 * t;
        let r = 2.0 + offset * (1.0 - (-t).exp());
        let (x, y) = (2.0 + r * a.cos(), 2.0 + r * a.sin());
        let c = chatter * if k.is_multiple_of(2) { 1.0 } else { -1.0 };
        TraceRow {
            x,
            y,
            theta: a + std::f64::consts::FRAC_PI_2,
            x_r: 2.0 + 2.0 * a.cos(),
            y_r: 2.0 + 2.0 * a.sin(),
            theta_r: a + std::f64::consts::FRAC_PI_2,
            w: [16.0 + c, 15.8 - c],
            w_ref: [16.0, 15.8],
            torque: [0.5 + c, 0.45 - c],
            s: [c, -c],
            d: [40.0 * (3.0 * t).sin(), -30.0],
            d_hat: [38.0 * (3.0 * t).sin(), -29.0],
            region: map.region_at(x, y),
            e_x: offset,
            e_y: -offset / 2.0,
            e_theta: 0.01 * offset,
            ..TraceRow::default()
        }
    })
}

#[test]
fn plot_all_writes_every_figure_with_labels_and_legends() {
    let dir = scratch_dir("plots-all");
    let pid = circle(0.15, 0.0, false, 12);
    let smc = circle(0.005, 0.05, false, 12);
    let ndo = circle(1e-5, 0.01, true, 12);
    let traces = [
        (Controller::PidFwd, &pid),
        (Controller::Smc, &smc),
        (Controller::SmcNdo, &ndo),
    ];
    let files = plot_all(&dir, &traces, &sectors()).unwrap();
    assert_eq!(files.len(), Figure::ALL.len());
    for (path, fig) in files.iter().zip(Figure::ALL) {
        assert_eq!(path.file_name().unwrap(), fig.file_name());
        let svg = std::fs::read_to_string(path).unwrap();
        assert!(svg.starts_with("<svg"), "{}", fig.file_name());
        assert!(svg.contains(fig.caption()), "{}", fig.file_name());
        assert!(svg.contains("SMC-NDO"), "{}: legend", fig.file_name());
        let axis = if fig == Figure::Trajectory {
            "x [m]"
        } else {
            "t [s]"
        };
        assert!(svg.contains(axis), "{}: axis label", fig.file_name());
        assert!(
            svg.len() < 2_000_000,
            "{} is {} bytes",
            fig.file_name(),
            svg.len()
        );
    }
    let traj = std::fs::read_to_string(dir.join("fig03_trajectory.svg")).unwrap();
    for name in [
        "very rough",
        "slightly rough",
        "flat",
        "reference",
        "PID-fwd",
    ] {
        assert!(traj.contains(name), "trajectory legend lacks {name}");
    }
    let terrain = std::fs::read_to_string(dir.join("fig11_disturbance_terrain.svg")).unwrap();
    assert!(
        terrain.contains("slightly rough"),
        "region names on the axis"
    );
}

#[test]
fn observer_figure_is_skipped_without_an_observer() {
    let dir = scratch_dir("plots-no-observer");
    let smc = circle(0.005, 0.05, false, 6);
    let files = plot_all(&dir, &[(Controller::Smc, &smc)], &sectors()).unwrap();
    assert_eq!(files.len(), Figure::ALL.len() - 1);
    assert!(!dir.join(Figure::Observer.file_name()).exists());
}

#[test]
fn no_traces_is_an_error() {
    let e = render(Figure::Torques, &[], &sectors()).unwrap_err();
    assert!(matches!(e, PlotError::NoTraces));
}

#[test]
fn envelope_keeps_isolated_peaks_and_bounds_the_point_count() {
    let tr = synthetic(1e-3, 40_000, false, |k, _| TraceRow {
        torque: [
            if k == 12_345 {
                3.0
            } else if k == 30_001 {
                -2.5
            } else {
                0.1
            },
            0.0,
        ],
        ..TraceRow::default()
    });
    let pts = envelope(&tr, &|t, k| t.torque[k][0]);
    assert!(pts.len() <= 2 * MAX_BUCKETS);
    assert!(pts.contains(&(tr.t[12_345], 3.0)));
    assert!(pts.contains(&(tr.t[30_001], -2.5)));
    assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
}

#[test]
fn ranges_ignore_non_finite_values() {
    assert_eq!(range_of([f64::NAN, f64::INFINITY].into_iter()), -1.0..1.0);
    let r = range_of([0.0, 10.0, f64::NAN].into_iter());
    assert_eq!(r, -0.5..10.5);
    let flat = range_of([2.0, 2.0].into_iter());
    assert!(flat.start < 2.0 && flat.end > 2.0);
}

#[test]
fn a_controller_whose_range_dwarfs_the_others_gets_its_own_panel() {
    let wild = circle(0.15, 2.0, false, 6);
    let smc = circle(0.005, 0.05, false, 6);
    let ndo = circle(1e-5, 0.01, true, 6);
    let traces = [
        (Controller::PidFwd, &wild),
        (Controller::Smc, &smc),
        (Controller::SmcNdo, &ndo),
    ];
    let svg = render(Figure::Torques, &traces, &sectors())
        .unwrap()
        .unwrap();
    assert!(svg.contains("τ right [N m] (PID-fwd alone)"), "own panel");
    assert!(svg.contains("τ left [N m] (PID-fwd alone)"), "own panel");
    // Without it, nothing dwarfs anything: two panels, none alone.
    let calm = render(Figure::Torques, &traces[1..], &sectors())
        .unwrap()
        .unwrap();
    assert!(!calm.contains("alone"));
}

#[test]
fn deviation_is_in_mm_on_a_log_axis_with_f32_minus_fixed_below() {
    let ndo = circle(1e-5, 0.01, true, 6);
    let fixed = circle(1.1e-5, 0.01, true, 6);
    let both = [
        (Controller::SmcNdo, &ndo),
        (Controller::SmcNdoFixed, &fixed),
    ];
    let svg = render(Figure::Deviation, &both, &sectors())
        .unwrap()
        .unwrap();
    assert!(svg.contains("deviation [mm] (log)"));
    assert!(svg.contains("deviation f32 − fixed [mm]"));
    // plotters writes a label as `>\n1e-2\n<`.
    assert!(
        !svg.contains(">1e-") && !svg.contains(">\n1e-"),
        "no exponent labels on the mm axis"
    );
    let one = render(Figure::Deviation, &both[..1], &sectors())
        .unwrap()
        .unwrap();
    assert!(!one.contains("f32 − fixed"), "no difference without both");
    assert_eq!(decimal_label(&0.001), "0.001");
    assert_eq!(decimal_label(&100.0), "100");
}

#[test]
fn the_trajectory_window_covers_any_path_and_its_robots() {
    // A straight path far from the paper's circle, one robot 0.5 m off it at the end.
    let line = synthetic(1e-3, 2000, false, |_, t| TraceRow {
        x: 10.0 + 5.0 * t,
        y: -3.0 + 0.25 * t,
        x_r: 10.0 + 5.0 * t,
        y_r: -3.0,
        ..TraceRow::default()
    });
    let (xr, yr) = xy_window(&[(Controller::Pid, &line)]);
    for (x, y) in [(10.0, -3.0), (20.0, -3.0), (20.0, -2.5)] {
        assert!(
            xr.contains(&x) && yr.contains(&y),
            "({x}, {y}) in {xr:?} × {yr:?}"
        );
    }
    assert!(
        (xr.end - xr.start - (yr.end - yr.start)).abs() < 1e-9,
        "square"
    );
    assert!(!xr.contains(&2.0), "not the paper's circle: {xr:?}");
    let svg = render(Figure::Trajectory, &[(Controller::Pid, &line)], &sectors())
        .unwrap()
        .unwrap();
    assert!(svg.contains("reference"));
}
