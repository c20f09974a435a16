//! The report shows every metric, every claim with its numbers, figures and placeholders.

use super::*;
use crate::verdict::claims::evaluate;

fn metrics(dev_rms: f64, observer: bool) -> Metrics {
    Metrics {
        dev_rms,
        dev_max: 2.0 * dev_rms,
        dev_max_all: 0.2,
        iae_ex: 0.5,
        iae_ey: 0.25,
        iae_eth: 0.125,
        tv_u: 12.5,
        hf_u: 0.0625,
        s_rms: 0.03,
        t_conv: observer.then_some(0.42),
        ndo_rms: observer.then_some(1.5),
        d_rms: 20.0,
        d_peak: 55.0,
        energy_u2: 10.0,
        sat_frac: 0.0,
        speed_err_rms: 0.0,
    }
}

fn report() -> Report {
    let mut m = ControllerMetrics::new();
    m.insert(Controller::Smc, metrics(0.9e-3, false));
    m.insert(Controller::SmcNdo, metrics(0.012e-3, true));
    Report {
        presets: vec![PresetReport {
            preset: "paper-figures".into(),
            claims: evaluate("paper-figures", &m),
            metrics: m,
            figures: vec![(
                "Fig. 8".into(),
                PathBuf::from("paper-figures/fig08_deviation.svg"),
            )],
        }],
        agreement: Some("f32 vs fixed: agree".into()),
        ..Report::default()
    }
}

#[test]
fn markdown_has_metrics_claims_figures_and_placeholders() {
    let md = render_markdown(&report());
    assert!(md.contains("## Preset `paper-figures`"));
    for c in &COLUMNS {
        assert!(md.contains(c.header), "missing column {}", c.header);
    }
    // dev_rms 0.012 mm and dev_max 0.024 mm of SMC-NDO, t_conv absent for SMC.
    assert!(md.contains("| `smc_ndo` | 0.0120 | 0.0240 |"), "{md}");
    assert!(md.contains("| `smc` | 0.900 | 1.80 |"), "{md}");
    assert!(md.contains("| 0.420 |") && md.contains("| — |"));
    assert!(md.contains("✅ holds | SMC-NDO dev_rms 0.0120 mm < SMC dev_rms/10 = 0.0900 mm"));
    assert!(md.contains("➖ not evaluated | needs pid_fwd (not run)"));
    assert!(md.contains("![Fig. 8](paper-figures/fig08_deviation.svg)"));
    assert!(md.contains("## Agreement checks\n\nf32 vs fixed: agree"));
    assert!(md.contains(&format!("## Studies\n\n{PLACEHOLDER}")));
    assert!(md.contains(&format!("## Cycle-time budget\n\n{PLACEHOLDER}")));
}

#[test]
fn metrics_json_is_nested_by_preset_and_controller() {
    let v: serde_json::Value = serde_json::from_str(&metrics_json(&report()).unwrap()).unwrap();
    let ndo = &v["paper-figures"]["smc_ndo"];
    assert_eq!(ndo["dev_rms"], 0.012e-3);
    assert_eq!(ndo["t_conv"], 0.42);
    assert!(v["paper-figures"]["smc"].get("ndo_rms").is_none());
    assert_eq!(v.as_object().unwrap().len(), 1);
}

#[test]
fn headline_table_is_aligned_with_one_row_per_run() {
    let t = headline_table(&report());
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines.len(), 4, "{t}");
    assert!(lines[0].starts_with("preset"));
    assert!(lines[1].chars().all(|c| c == '-'));
    assert!(lines[2].starts_with("paper-figures  smc "));
    assert!(lines[0].ends_with("ndo_rms  sat_frac %"), "{t}");
    let cells = |l: &str| l.split_whitespace().map(str::to_owned).collect::<Vec<_>>();
    let smc_ndo = cells(lines[3]);
    assert!(
        smc_ndo[1] == "smc_ndo" && lines[3].contains("0.0120"),
        "{t}"
    );
    assert_eq!(
        smc_ndo[smc_ndo.len() - 2],
        "1.50",
        "ndo_rms before sat_frac: {t}"
    );
    let smc = cells(lines[2]);
    assert_eq!(smc[smc.len() - 2], "—", "no observer: ndo_rms blank: {t}");
    // Right-aligned numeric columns end at the same character position.
    assert_eq!(lines[2].chars().count(), lines[3].chars().count());
}
