//! `write_outputs` on synthetic traces writes every file.

use super::*;
use crate::report::PresetReport;
use crate::report::plots::FnRegionMap;
use crate::scenario::Scenario;
use crate::sim::trace::TraceRow;
use crate::test_util::{scratch_dir, synthetic};
use crate::verdict::claims::evaluate;
use crate::verdict::metrics::MetricsConfig;
use crate::verdict::score::score_runs;
use std::collections::BTreeMap;

fn trace(observer: bool, offset: f64) -> Trace {
    synthetic(1e-3, 6000, observer, |k, t| TraceRow {
        x: 4.0 + offset,
        x_r: 4.0,
        y: t,
        y_r: t,
        torque: [0.5, if k.is_multiple_of(2) { 0.4 } else { 0.6 }],
        s: [0.01, 0.01],
        region: usize::from(t > 3.0),
        ..TraceRow::default()
    })
}

#[test]
fn writes_traces_figures_metrics_and_report() {
    let out = scratch_dir("run-outputs");
    let mut traces = BTreeMap::new();
    traces.insert(Controller::Smc, trace(false, 2e-3));
    traces.insert(Controller::SmcNdo, trace(true, 1e-5));
    let runs = [PresetRun {
        preset: "paper-figures".into(),
        traces,
    }];
    let map = FnRegionMap {
        region: |_: f64, y: f64| usize::from(y > 3.0),
        names: vec!["rough".into(), "flat".into()],
    };
    let metrics = score_runs(&runs, &Scenario::default(), &MetricsConfig::default()).unwrap();
    let report = Report {
        presets: metrics
            .iter()
            .map(|(p, m)| PresetReport {
                preset: p.clone(),
                metrics: m.clone(),
                claims: evaluate(p, m),
                figures: Vec::new(),
            })
            .collect(),
        ..Report::default()
    };
    let r = write_outputs(&out, &runs, &map, &OutputsSection::default(), report).unwrap();
    for f in [
        "smc.csv",
        "smc_ndo.csv",
        "fig03_trajectory.svg",
        "fig10_observer.svg",
    ] {
        assert!(out.join("paper-figures").join(f).is_file(), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    // Constant 2 mm offset: dev_rms = 2 mm exactly.
    let dev = json["paper-figures"]["smc"]["dev_rms"].as_f64().unwrap();
    assert!((dev - 2e-3).abs() < 1e-12);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains(
        "![Fig. 3 — Trajectory tracking over the terrain map](paper-figures/fig03_trajectory.svg)"
    ));
    assert!(md.contains("SMC-NDO dev_rms 0.0100 mm < SMC dev_rms/10 = 0.200 mm"));
    assert_eq!(r.presets[0].claims.len(), 10);
    assert_eq!(r.presets[0].figures.len(), 9);
    let findings: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("findings.json")).unwrap()).unwrap();
    assert_eq!(findings["findings"].as_array().unwrap().len(), 10);
    assert_eq!(
        findings["findings"][0]["id"],
        "smc_ndo_dev_rms_tenth_of_smc"
    );
    assert_eq!(findings["findings"][0]["verdict"], "holds");
}

#[test]
fn short_trace_is_a_named_metrics_error() {
    let mut traces = BTreeMap::new();
    traces.insert(
        Controller::Pid,
        synthetic(1e-3, 10, false, |_, _| TraceRow::default()),
    );
    let runs = [PresetRun {
        preset: "p".into(),
        traces,
    }];
    let e = score_runs(&runs, &Scenario::default(), &MetricsConfig::default()).unwrap_err();
    assert!(e.to_string().starts_with("metrics of p/pid:"), "{e}");
}
