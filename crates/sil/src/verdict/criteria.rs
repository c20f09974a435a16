//! The scenario's own pass criteria, checked before anything runs and judged on the
//! metrics like the paper's claims.

use super::finding::{Finding, Verdict};
use super::metrics::{ControllerMetrics, Metrics};
use crate::format::sig;
use crate::scenario::{Bound, Criterion, Scenario, ScenarioError};
use std::collections::BTreeMap;

/// The metrics a criterion may name (metrics.json's keys).
pub const METRICS: [&str; 16] = [
    "dev_rms",
    "dev_max",
    "dev_max_all",
    "iae_ex",
    "iae_ey",
    "iae_eth",
    "tv_u",
    "hf_u",
    "s_rms",
    "t_conv",
    "ndo_rms",
    "d_rms",
    "d_peak",
    "energy_u2",
    "sat_frac",
    "speed_err_rms",
];

/// The id of criterion `i` (its `name`, else its index).
pub fn id(i: usize, c: &Criterion) -> String {
    match &c.name {
        Some(n) => format!("criterion.{n}"),
        None => format!("criterion.{i}"),
    }
}

/// `metric` of `m`; `None` for a metric the run did not produce (`t_conv` never reached,
/// `ndo_rms` without an observer).
fn value(m: &Metrics, metric: &str) -> Option<f64> {
    serde_json::to_value(m).ok()?.get(metric)?.as_f64()
}

/// Checks every criterion: a known metric, a controller and preset the scenario runs,
/// exactly one bound, a finite bound.
pub fn validate(scenario: &Scenario) -> Result<(), ScenarioError> {
    for (i, c) in scenario.criteria.iter().enumerate() {
        let err = |field: &str, message: String| {
            scenario.locate(ScenarioError::new(format!("criteria[{i}]{field}"), message))
        };
        if !METRICS.contains(&c.metric.as_str()) {
            return Err(err(
                ".metric",
                format!(
                    "unknown metric `{}`: one of {}",
                    c.metric,
                    METRICS.join(", ")
                ),
            ));
        }
        let runs = |x| scenario.controllers.contains(x);
        if !runs(&c.controller) {
            return Err(err(
                ".controller",
                format!("`{}` is not one of `controllers`", c.controller),
            ));
        }
        if let Some(p) = &c.preset
            && !scenario.presets.contains(p)
        {
            return Err(err(".preset", format!("`{p}` is not one of `presets`")));
        }
        match c.bound() {
            None => {
                return Err(err(
                    "",
                    "needs exactly one of max, min, below, above".to_string(),
                ));
            }
            Some(Bound::Max(v) | Bound::Min(v)) if !v.is_finite() => {
                return Err(err("", "the bound must be a finite number".to_string()));
            }
            Some(Bound::Below(o) | Bound::Above(o)) if !runs(&o) => {
                return Err(err("", format!("`{o}` is not one of `controllers`")));
            }
            _ => {}
        }
        if let Some(name) = &c.name
            && scenario.criteria[..i]
                .iter()
                .any(|d| d.name.as_ref() == Some(name))
        {
            return Err(err(".name", format!("`{name}` is used twice")));
        }
    }
    Ok(())
}

/// Every criterion on every preset it names, as findings `criterion.<name or index>`.
pub fn findings(
    scenario: &Scenario,
    metrics: &BTreeMap<String, ControllerMetrics>,
) -> Vec<Finding> {
    let mut out = Vec::new();
    for (i, c) in scenario.criteria.iter().enumerate() {
        for (preset, m) in metrics {
            if c.preset.as_ref().is_some_and(|p| p != preset) {
                continue;
            }
            let finding = Finding::new(id(i, c), c.statement(), true)
                .on(preset)
                .of(c.controller);
            let Some(x) = m.get(&c.controller).and_then(|m| value(m, &c.metric)) else {
                out.push(
                    finding
                        .with_verdict(Verdict::Fails)
                        .with_detail(format!("{} has no {} in this run", c.controller, c.metric)),
                );
                continue;
            };
            let other = |o| m.get(&o).and_then(|m| value(m, &c.metric));
            let (ok, detail) = match c.bound() {
                Some(Bound::Max(v)) => (x <= v, format!("{} ({} ≤ {v})", sig(x), c.metric)),
                Some(Bound::Min(v)) => (x >= v, format!("{} ({} ≥ {v})", sig(x), c.metric)),
                Some(Bound::Below(o)) => match other(o) {
                    Some(y) => (x < y, format!("{} vs {o} {}", sig(x), sig(y))),
                    None => (false, format!("{o} has no {} in this run", c.metric)),
                },
                Some(Bound::Above(o)) => match other(o) {
                    Some(y) => (x > y, format!("{} vs {o} {}", sig(x), sig(y))),
                    None => (false, format!("{o} has no {} in this run", c.metric)),
                },
                None => (false, "no bound".to_string()),
            };
            out.push(finding.with_verdict(Verdict::of(ok)).with_detail(detail));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Controller;

    fn scenario(criteria: &str) -> Result<Scenario, ScenarioError> {
        let s = Scenario::from_toml_str(&format!(
            "presets = [\"paper-table\"]\ncontrollers = [\"smc\", \"smc_ndo\"]\n{criteria}"
        ))?;
        validate(&s)?;
        Ok(s)
    }

    fn metrics(dev_max: f64, hf_u: [f64; 2]) -> BTreeMap<String, ControllerMetrics> {
        let mut m = ControllerMetrics::new();
        for (c, h) in [Controller::Smc, Controller::SmcNdo].into_iter().zip(hf_u) {
            m.insert(
                c,
                Metrics {
                    dev_max,
                    hf_u: h,
                    ..crate::test_util::zero_metrics()
                },
            );
        }
        BTreeMap::from([("paper-table".to_string(), m)])
    }

    #[test]
    fn bounds_and_comparisons_are_judged_both_ways() {
        let s = scenario(
            "[[criteria]]\nname = \"tight\"\nmetric = \"dev_max\"\ncontroller = \"smc_ndo\"\nmax = 5e-3\n\
             [[criteria]]\nmetric = \"hf_u\"\ncontroller = \"smc_ndo\"\nbelow = \"smc\"\n",
        )
        .unwrap();
        let pass = findings(&s, &metrics(1e-3, [0.2, 0.1]));
        assert_eq!(pass.len(), 2);
        assert!(pass.iter().all(Finding::passed), "{pass:?}");
        assert_eq!(pass[0].id, "criterion.tight");
        assert_eq!(pass[1].id, "criterion.1");
        assert_eq!(pass[1].statement, "smc_ndo hf_u < smc hf_u");
        let fail = findings(&s, &metrics(6e-3, [0.1, 0.2]));
        assert!(fail.iter().all(|f| f.verdict == Verdict::Fails), "{fail:?}");
        assert_eq!(fail[0].detail, "0.00600 (dev_max ≤ 0.005)");
    }

    #[test]
    fn bad_criteria_are_named_with_their_line() {
        for (text, want) in [
            (
                "[[criteria]]\nmetric = \"dev\"\ncontroller = \"smc\"\nmax = 1.0\n",
                "criteria[0].metric (line 4): unknown metric `dev`",
            ),
            (
                "[[criteria]]\nmetric = \"dev_rms\"\ncontroller = \"pid\"\nmax = 1.0\n",
                "criteria[0].controller (line 5): `pid` is not one of",
            ),
            (
                "[[criteria]]\nmetric = \"dev_rms\"\ncontroller = \"smc\"\n",
                "criteria[0] (line 3): needs exactly one of",
            ),
            (
                "[[criteria]]\nmetric = \"dev_rms\"\ncontroller = \"smc\"\nmax = 1.0\nmin = 0.0\n",
                "criteria[0] (line 3): needs exactly one of",
            ),
        ] {
            let e = scenario(text).unwrap_err().to_string();
            assert!(e.starts_with(want), "{want}\n got {e}");
        }
    }
}
