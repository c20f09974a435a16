//! Each metric against a synthetic trace whose value is known in closed form.

use super::*;
use crate::sim::trace::TraceRow;
use crate::test_util::synthetic;
use std::f64::consts::PI;

const TS: f64 = 1e-3;
/// 6 s at 1 kHz: the default window t ≥ 5 s holds exactly 1000 samples.
const N: usize = 6000;
const K0: usize = 5000;

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
}

fn compute(tr: &Trace) -> Metrics {
    Metrics::compute(tr, &MetricsConfig::default()).unwrap()
}

#[test]
fn window_index_is_robust_to_rounding() {
    assert_eq!(first_index_at(5.0, 1e-3), 5000);
    assert_eq!(first_index_at(5.0, 0.1), 50);
    assert_eq!(first_index_at(1.0, 0.3), 4);
    assert_eq!(first_index_at(0.0, 1e-3), 0);
}

#[test]
fn deviation_metrics_use_the_window_and_the_whole_run() {
    let tr = synthetic(TS, N, false, |k, _| {
        let dev = if k == 1000 {
            0.5
        } else if k < K0 {
            0.02
        } else if k.is_multiple_of(2) {
            0.003
        } else {
            0.004
        };
        TraceRow {
            x: 1.0 + dev,
            x_r: 1.0,
            y: -2.0,
            y_r: -2.0,
            ..TraceRow::default()
        }
    });
    let m = compute(&tr);
    close(m.dev_rms, (12.5f64).sqrt() * 1e-3, 1e-12);
    close(m.dev_max, 0.004, 1e-12);
    close(m.dev_max_all, 0.5, 1e-12);
}

#[test]
fn iae_sums_abs_error_times_period_over_the_whole_run() {
    let tr = synthetic(TS, N, false, |k, _| TraceRow {
        e_x: if k.is_multiple_of(2) { 0.2 } else { -0.2 },
        e_y: -0.1,
        e_theta: 0.05,
        ..TraceRow::default()
    });
    let m = compute(&tr);
    // 6000 samples · 1 ms = 6 s of constant |e|.
    close(m.iae_ex, 0.2 * 6.0, 1e-9);
    close(m.iae_ey, 0.1 * 6.0, 1e-9);
    close(m.iae_eth, 0.05 * 6.0, 1e-9);
}

#[test]
fn tv_u_of_a_ramp_counts_only_steps_inside_the_window() {
    let (a, b) = (2.0, 1.0); // N m/s
    let tr = synthetic(TS, N, false, |k, t| TraceRow {
        // A 50 N m jump into the window (k0 − 1 → k0) and noise before it must not count.
        torque: [a * t + if k < K0 { 50.0 } else { 0.0 }, -b * t],
        ..TraceRow::default()
    });
    let m = compute(&tr);
    // 999 steps of (a + b)·T_s over a 1000-sample (1 s) window.
    let nw = (N - K0) as f64;
    close(m.tv_u, (a + b) * (nw - 1.0) / nw, 1e-9);
}

#[test]
fn hf_u_is_the_rms_above_50_hz_combined_over_wheels() {
    let w = |f: f64, t: f64| (2.0 * PI * f * t).sin();
    let tr = synthetic(TS, N, false, |_, t| TraceRow {
        torque: [
            // 5 Hz and exactly 50 Hz stay out; 100 Hz (amplitude 1) counts.
            0.7 + 2.0 * w(5.0, t) + 0.8 * w(50.0, t) + 1.0 * w(100.0, t),
            // 20 Hz stays out; 200 Hz (amplitude 0.5) counts.
            -0.3 + 1.5 * w(20.0, t) + 0.5 * (2.0 * PI * 200.0 * t).cos(),
        ],
        ..TraceRow::default()
    });
    let m = compute(&tr);
    // Per-wheel power above 50 Hz: A²/2 = 0.5 and 0.125; RMS over wheels.
    close(m.hf_u, ((0.5 + 0.125) / 2.0f64).sqrt(), 1e-9);
}

#[test]
fn hf_u_of_a_slow_signal_is_zero() {
    let tr = synthetic(TS, N, false, |_, t| TraceRow {
        torque: [3.0 * (2.0 * PI * 7.0 * t).sin(), 1.0],
        ..TraceRow::default()
    });
    close(compute(&tr).hf_u, 0.0, 1e-9);
}

#[test]
fn s_rms_d_rms_d_peak_use_the_window() {
    let tr = synthetic(TS, N, false, |k, _| {
        let inside = k >= K0;
        TraceRow {
            s: if inside { [0.3, -0.4] } else { [10.0, 10.0] },
            d: if inside { [3.0, -4.0] } else { [100.0, -100.0] },
            ..TraceRow::default()
        }
    });
    let m = compute(&tr);
    close(m.s_rms, (0.125f64).sqrt(), 1e-12);
    close(m.d_rms, (12.5f64).sqrt(), 1e-12);
    close(m.d_peak, 4.0, 0.0);
}

fn step_cfg() -> MetricsConfig {
    MetricsConfig {
        window_start_s: 0.0,
        ..MetricsConfig::default()
    }
}

/// |s| = 1 rad/s before `t_in`, then within Φ = 0.1 (exactly Φ on the left wheel).
fn step_trace(n: usize, t_in: f64, blip_at: Option<usize>) -> Trace {
    synthetic(TS, n, false, |k, t| TraceRow {
        s: if t < t_in - 1e-9 {
            [1.0, -1.0]
        } else if Some(k) == blip_at {
            [0.0, 0.1001]
        } else {
            [0.05, -0.1]
        },
        ..TraceRow::default()
    })
}

#[test]
fn t_conv_of_a_step_is_the_step_time() {
    let m = Metrics::compute(&step_trace(N, 2.5, None), &step_cfg()).unwrap();
    assert_eq!(m.t_conv, Some(2.5));
}

#[test]
fn t_conv_restarts_after_leaving_the_boundary_layer() {
    let m = Metrics::compute(&step_trace(N, 2.5, Some(3000)), &step_cfg()).unwrap();
    close(m.t_conv.unwrap(), 3.001, 1e-12);
}

#[test]
fn t_conv_needs_the_full_hold_inside_the_trace() {
    // Inside from k = 2500; 1000 samples needed: k = 2500..=3499.
    let m = Metrics::compute(&step_trace(3500, 2.5, None), &step_cfg()).unwrap();
    assert_eq!(m.t_conv, Some(2.5));
    let m = Metrics::compute(&step_trace(3499, 2.5, None), &step_cfg()).unwrap();
    assert_eq!(m.t_conv, None);
}

#[test]
fn ndo_rms_only_for_observers_and_from_1_s() {
    let row = |k: usize, t: f64| TraceRow {
        d: [20.0, -20.0],
        d_hat: if t < 1.0 - 1e-9 {
            [10.0, -30.0]
        } else if k.is_multiple_of(2) {
            [20.5, -20.5]
        } else {
            [19.5, -19.5]
        },
        ..TraceRow::default()
    };
    let m = compute(&synthetic(TS, N, true, row));
    close(m.ndo_rms.unwrap(), 0.5, 1e-12);
    assert_eq!(compute(&synthetic(TS, N, false, row)).ndo_rms, None);
}

#[test]
fn energy_and_sat_frac() {
    let tr = synthetic(TS, N, false, |k, _| TraceRow {
        torque: [1.0, -2.0],
        saturated: if k < K0 {
            [true, true]
        } else {
            [k < K0 + 250, k >= N - 100]
        },
        ..TraceRow::default()
    });
    let m = compute(&tr);
    close(m.energy_u2, (1.0 + 4.0) * 6.0, 1e-9);
    close(m.sat_frac, 350.0 / 2000.0, 1e-15);
}

#[test]
fn json_has_exactly_the_spec_names() {
    let tr = step_trace(N, 0.5, None);
    let mut tr_obs = Trace::new(TS, true).unwrap();
    for k in 0..N {
        tr_obs.push(&TraceRow {
            s: if k < 500 { [1.0, 1.0] } else { [0.0, 0.0] },
            ..TraceRow::default()
        });
    }
    // The names a criterion may use are the metrics spec §5 defines, as metrics.json has them.
    let spec = crate::verdict::criteria::METRICS;
    let keys = |m: &Metrics| -> Vec<String> {
        let v = serde_json::to_value(m).unwrap();
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    let mut all: Vec<String> = spec.iter().map(|s| s.to_string()).collect();
    all.sort();
    assert_eq!(keys(&compute(&tr_obs)), all);
    let no_obs: Vec<String> = all.iter().filter(|k| *k != "ndo_rms").cloned().collect();
    assert_eq!(keys(&compute(&tr)), no_obs);
    let never = compute(&step_trace(N, 100.0, None));
    assert!(!keys(&never).contains(&"t_conv".to_string()));
}

#[test]
fn errors_name_the_problem() {
    let short = synthetic(TS, 5001, false, |_, _| TraceRow::default());
    assert_eq!(
        Metrics::compute(&short, &MetricsConfig::default()),
        Err(MetricsError::WindowTooShort {
            len: 5001,
            window_start_s: 5.0
        })
    );
    let cfg = MetricsConfig {
        boundary_layer: f64::NAN,
        ..MetricsConfig::default()
    };
    let e = Metrics::compute(&step_trace(N, 1.0, None), &cfg).unwrap_err();
    assert!(matches!(
        e,
        MetricsError::Config {
            field: "boundary_layer",
            ..
        }
    ));
    assert!(e.to_string().contains("boundary_layer"));
}

#[test]
fn t_conv_tests_s_against_the_controllers_own_boundary_layer() {
    use crate::controller::Controller;
    use crate::scenario::Scenario;
    let s = Scenario::from_toml_str("[smc]\nboundary_layer = 0.25\n").unwrap();
    let base = MetricsConfig::default();
    assert_eq!(
        base.for_controller(&s, Controller::Smc).boundary_layer,
        0.25
    );
    assert_eq!(base.for_controller(&s, Controller::Pid).boundary_layer, 0.1);
    // |s| = 0.2 throughout: inside Φ = 0.25 from the start, never inside 0.1.
    let t = synthetic(1e-3, 8000, false, |_, _| TraceRow {
        s: [0.2, 0.2],
        ..TraceRow::default()
    });
    let wide = Metrics::compute(&t, &base.for_controller(&s, Controller::Smc)).unwrap();
    let narrow = Metrics::compute(&t, &base.for_controller(&s, Controller::Pid)).unwrap();
    assert_eq!(wide.t_conv, Some(0.0));
    assert_eq!(narrow.t_conv, None);
}
