//! The Soak section of report.md and `soak.json`.

use super::status::Status;
use super::table::cell;
use crate::controller::Controller;
use crate::scenario::KnownDeviation;
use crate::verdict::soak::{MAX_RATIO, MEAN_SHIFT, RMS_RATIO, SoakReport, WindowStats};
use std::fmt::Write;

/// A soak run's status: its most serious finding's (`all_finite` included).
pub fn run_status<'a>(
    r: &SoakReport,
    controller: Controller,
    known: &'a [KnownDeviation],
) -> Status<'a> {
    Status::worst(
        r.findings()
            .iter()
            .filter(|f| f.controller == Some(controller))
            .map(|f| Status::of(f, known)),
    )
}

/// A run's status in words: `passes`, `fails`, `known deviation: <id>`, ….
fn run_words(s: Status<'_>) -> String {
    match s {
        Status::Holds => "passes".to_string(),
        other => other.text(),
    }
}

/// The Soak section: settings, wall time, per controller the windows and the checks;
/// failures the scenario lists in `known` are shown as known deviations.
pub fn soak_markdown(r: &SoakReport, known: &[KnownDeviation]) -> String {
    let s = &r.section;
    let steps = (s.duration_s / r.period_s).round();
    let mut md = format!(
        "`{}` for {} s of simulated time ({steps:.0} periods per controller) with white \
         wheel-speed noise σ = {} rad/s (seed {}), statistics streamed per {} s window (t ≥ 5 s; \
         no trace kept). Wall time of the {} runs on the rayon pool: **{:.2} s**. Checks, first \
         window against last (growth only: a better last window is no failure): deviation RMS \
         and d̂ RMS at most {RMS_RATIO} × the first's, deviation max at most {MAX_RATIO} ×, d̂ \
         mean shift ≤ {MEAN_SHIFT} × first d̂ RMS, and no state's \
         largest magnitude (|w|, |d̂|, |s|, |τ before clamp|, |e_θ|) above {MAX_RATIO} × the \
         first window's. `--check` enforces `smc_ndo`'s.\n",
        r.preset,
        s.duration_s,
        s.noise_std_dev,
        s.noise_seed,
        s.window_s,
        r.runs.len(),
        r.wall_s
    );
    for run in &r.runs {
        let verdict = match run_status(r, run.controller, known) {
            Status::Holds => "passes".to_string(),
            Status::Fails => "**fails**".to_string(),
            other => other.text(),
        };
        let _ = write!(
            md,
            "\n#### `{}`: {verdict} (run {:.2} s wall{})\n\n| window [s] | dev RMS [mm] | dev max \
             [mm] | d̂ mean R / L [rad/s²] | d̂ RMS R / L | (d − d̂) RMS | max \\|w\\| | max \\|s\\| | \
             max \\|τ unsat\\| [N m] | max \\|e_θ\\| [rad] | sat |\n\
             |---|---:|---:|---|---|---:|---:|---:|---:|---:|---:|\n",
            run.controller,
            run.wall_s,
            if run.all_finite {
                ""
            } else {
                ", **non-finite values**"
            }
        );
        for w in &run.windows {
            let _ = writeln!(md, "{}", window_row(w));
        }
        md.push_str("\n| check | result | numbers |\n|---|---|---|\n");
        // The checks as judged (a baseline's reported only), not as measured.
        let judged = r.findings();
        let checks = judged
            .iter()
            .filter(|f| f.controller == Some(run.controller) && f.id != "soak.all_finite");
        for c in checks {
            let _ = writeln!(
                md,
                "| {} | {} | {} |",
                cell(&c.statement),
                Status::of(c, known).markdown(),
                cell(&c.detail)
            );
        }
    }
    md
}

fn window_row(w: &WindowStats) -> String {
    format!(
        "| {:.0}–{:.0} | {:.4} | {:.4} | {:.3} / {:.3} | {:.3} / {:.3} | {:.3} | {:.3} | {:.4} | {:.4} | {:.2e} | {:.4} |",
        w.span_s[0],
        w.span_s[1],
        w.dev_rms * 1e3,
        w.dev_max * 1e3,
        w.d_hat_mean[0],
        w.d_hat_mean[1],
        w.d_hat_rms[0],
        w.d_hat_rms[1],
        w.ndo_error_rms,
        w.w_max,
        w.s_max,
        w.torque_unsat_max,
        w.e_theta_max,
        w.sat_frac
    )
}

/// `soak.json`: settings, tolerances, per controller the windows and checks (SI units).
pub fn soak_json(r: &SoakReport) -> Result<String, serde_json::Error> {
    let runs: Vec<serde_json::Value> = r
        .runs
        .iter()
        .map(|run| {
            serde_json::json!({
                "controller": run.controller,
                "passed": run.passed(),
                "all_finite": run.all_finite,
                "wall_s": run.wall_s,
                "windows": run.windows.iter().map(|w| serde_json::json!({
                    "span_s": w.span_s,
                    "samples": w.samples,
                    "dev_rms_m": w.dev_rms,
                    "dev_max_m": w.dev_max,
                    "d_hat_mean_rad_s2": w.d_hat_mean,
                    "d_hat_rms_rad_s2": w.d_hat_rms,
                    "ndo_error_rms_rad_s2": w.ndo_error_rms,
                    "w_max_rad_s": w.w_max,
                    "d_hat_max_rad_s2": w.d_hat_max,
                    "s_max_rad_s": w.s_max,
                    "torque_unsat_max_nm": w.torque_unsat_max,
                    "e_theta_max_rad": w.e_theta_max,
                    "sat_frac": w.sat_frac,
                })).collect::<Vec<_>>(),
                "checks": run.checks.iter().map(|c| serde_json::json!({
                    "name": c.statement, "passed": c.passed(), "detail": c.detail,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    serde_json::to_string_pretty(&serde_json::json!({
        "preset": r.preset,
        "duration_s": r.section.duration_s,
        "window_s": r.section.window_s,
        "noise_std_dev_rad_s": r.section.noise_std_dev,
        "noise_seed": r.section.noise_seed,
        "period_s": r.period_s,
        "tolerances": { "rms_ratio": RMS_RATIO, "max_ratio": MAX_RATIO, "mean_shift": MEAN_SHIFT },
        "wall_s": r.wall_s,
        "runs": runs,
    }))
}

/// A few terminal lines: per controller passes / fails / known deviation, first and last
/// window's deviation, wall time.
pub fn summary(r: &SoakReport, known: &[KnownDeviation]) -> String {
    let mut out = format!(
        "soak: {} s of `{}` per controller, {:.2} s wall on the pool\n",
        r.section.duration_s, r.preset, r.wall_s
    );
    let words: Vec<String> = r
        .runs
        .iter()
        .map(|run| run_words(run_status(r, run.controller, known)))
        .collect();
    let width = words.iter().map(|w| w.chars().count()).max().unwrap_or(0);
    for (run, verdict) in r.runs.iter().zip(&words) {
        let (Some(a), Some(b)) = (run.windows.first(), run.windows.last()) else {
            continue;
        };
        let _ = writeln!(
            out,
            "  {:<14} {verdict:<width$} dev RMS {:.4} → {:.4} mm, dev max {:.4} → {:.4} mm ({:.2} s)",
            run.controller.name(),
            a.dev_rms * 1e3,
            b.dev_rms * 1e3,
            a.dev_max * 1e3,
            b.dev_max * 1e3,
            run.wall_s
        );
    }
    out
}
