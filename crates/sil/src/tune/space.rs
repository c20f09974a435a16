//! The search space: a controller's tunable gains (and, on encoder counts, the speed
//! estimator's bandwidth) as a vector of natural logarithms, each within its
//! `[tune.bounds]`, and back into the scenario's own gain types.

use crate::controller::Controller;
use crate::export::shortest::shortest_floats;
use crate::scenario::{LawConfig, TuneBounds};
use ndo_smc::{EstimatorKind, EstimatorParams};

/// The knob of the speed estimator's bandwidth, named as the gains file sets it.
pub const ESTIMATOR_BANDWIDTH_FIELD: &str = "speed_estimator.bandwidth";

/// One point of the search: the controller's gains and the speed estimator it reads
/// (`None`: no encoder fitted, the controllers read the sensor's speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setting {
    /// The controller's gains.
    pub law: LawConfig,
    /// The estimator every member's controller reads, the same for every member.
    pub estimator: Option<EstimatorParams>,
}

/// One tunable gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knob {
    /// Its field in the controller's scenario section (`lambda`, `observer.gain`).
    pub field: &'static str,
    /// Its unit (`1/s`, `rad/s²`, `rad/s`).
    pub unit: &'static str,
    /// Bounds of its natural logarithm, \[ln lo, ln hi\].
    pub ln_bounds: [f64; 2],
}

/// The gains of one controller that the tuner varies; everything else (switching law,
/// discretisation, PI inertia mode, fixed point) stays as in the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Space {
    /// The controller tuned.
    pub controller: Controller,
    /// Its gains in the scenario (the start of the search).
    pub base: LawConfig,
    /// The gains varied, in vector order (the estimator's bandwidth last, when tuned).
    pub knobs: Vec<Knob>,
    /// The scenario's speed estimator (`None`: no encoder); its bandwidth is the start of
    /// the search when [`Self::tunes_estimator`].
    pub estimator: Option<EstimatorParams>,
}

fn knob(field: &'static str, unit: &'static str, [lo, hi]: [f64; 2]) -> Knob {
    Knob {
        field,
        unit,
        ln_bounds: [lo.ln(), hi.ln()],
    }
}

#[allow(clippy::cast_possible_truncation)] // the core's gains are f32
fn gain(x: f64) -> f32 {
    x.exp() as f32
}

impl Space {
    /// The space of `controller`, starting from `base` (its scenario gains), within `bounds`.
    pub fn new(controller: Controller, base: LawConfig, bounds: &TuneBounds) -> Self {
        let smc = [
            knob("lambda", "1/s", bounds.lambda),
            knob("switching_gain", "rad/s²", bounds.switching_gain),
            knob("boundary_layer", "rad/s", bounds.boundary_layer),
        ];
        let knobs = match base {
            LawConfig::Pi(_) => vec![knob("bandwidth", "rad/s", bounds.bandwidth)],
            LawConfig::Smc(_) => smc.to_vec(),
            LawConfig::Ndo { .. } => {
                let mut k = smc.to_vec();
                k.push(knob("observer.gain", "1/s", bounds.observer_gain));
                k
            }
        };
        Self {
            controller,
            base,
            knobs,
            estimator: None,
        }
    }

    /// The same space reading `estimator` (the scenario's, `None` without an encoder);
    /// when that estimator has a bandwidth (`pll`, `observer`), its bandwidth becomes
    /// one more knob within `bounds` \[rad/s\], after the controller's gains.
    #[must_use]
    pub fn with_estimator(mut self, estimator: Option<EstimatorParams>, bounds: [f64; 2]) -> Self {
        self.estimator = estimator;
        if self.tunes_estimator() {
            self.knobs
                .push(knob(ESTIMATOR_BANDWIDTH_FIELD, "rad/s", bounds));
        }
        self
    }

    /// Whether the estimator's bandwidth is a knob: an encoder is fitted and its
    /// estimator has a bandwidth (the `difference` estimator has none).
    pub fn tunes_estimator(&self) -> bool {
        self.estimator
            .is_some_and(|e| e.kind != EstimatorKind::Difference)
    }

    /// The start of the search as a [`Setting`]: the scenario's gains and estimator.
    pub fn base_setting(&self) -> Setting {
        Setting {
            law: self.base,
            estimator: self.estimator,
        }
    }

    /// The setting at `x`: [`Self::law`], and the estimator with the bandwidth exp(`x`)'s
    /// last entry (rounded to f32) when it is tuned, the scenario's otherwise.
    pub fn setting(&self, x: &[f64]) -> Setting {
        let law = self.law(x);
        let estimator = match self.estimator {
            Some(e) if self.tunes_estimator() => Some(EstimatorParams {
                bandwidth: gain(x.get(self.knobs.len() - 1).copied().unwrap_or(f64::NAN)),
                ..e
            }),
            other => other,
        };
        Setting { law, estimator }
    }

    /// `setting`'s varied values in their units, in vector order ([`Self::values`], then
    /// the estimator's bandwidth when tuned).
    pub fn setting_values(&self, setting: &Setting) -> Vec<f64> {
        let mut v = self.values(&setting.law);
        if self.tunes_estimator()
            && let Some(e) = setting.estimator
        {
            v.push(f64::from(e.bandwidth));
        }
        v
    }

    /// Number of gains varied.
    pub fn dims(&self) -> usize {
        self.knobs.len()
    }

    /// `x` moved into the bounds, and the squared distance it moved (in ln units²).
    pub fn project(&self, x: &[f64]) -> (Vec<f64>, f64) {
        let mut moved = 0.0;
        let inside = self
            .knobs
            .iter()
            .zip(x)
            .map(|(k, &v)| {
                let [lo, hi] = k.ln_bounds;
                let p = if v.is_nan() { lo } else { v.clamp(lo, hi) };
                moved += (v - p).powi(2);
                p
            })
            .collect();
        (inside, if moved.is_nan() { f64::MAX } else { moved })
    }

    /// The natural logarithms of `setting`'s varied values, in vector order.
    pub fn ln_gains(&self, setting: &Setting) -> Vec<f64> {
        self.setting_values(setting)
            .iter()
            .map(|v| v.ln())
            .collect()
    }

    /// The start of the search: the scenario's gains (and estimator bandwidth), moved
    /// into the bounds.
    pub fn start(&self) -> Vec<f64> {
        self.project(&self.ln_gains(&self.base_setting())).0
    }

    /// The law with the gains exp(`x`) (rounded to f32), the rest as in the scenario.
    pub fn law(&self, x: &[f64]) -> LawConfig {
        let at = |i: usize| gain(x.get(i).copied().unwrap_or(f64::NAN));
        let mut law = self.base;
        match &mut law {
            LawConfig::Pi(p) => p.bandwidth = at(0),
            LawConfig::Smc(g) => {
                (g.lambda, g.switching_gain, g.boundary_layer) = (at(0), at(1), at(2));
            }
            LawConfig::Ndo { gains, .. } => {
                let g = &mut gains.smc;
                (g.lambda, g.switching_gain, g.boundary_layer) = (at(0), at(1), at(2));
                gains.observer.gain = at(3);
            }
        }
        law
    }

    /// `law`'s varied gains in their units, in vector order.
    pub fn values(&self, law: &LawConfig) -> Vec<f64> {
        match law {
            LawConfig::Pi(p) => vec![f64::from(p.bandwidth)],
            LawConfig::Smc(g) => vec![
                f64::from(g.lambda),
                f64::from(g.switching_gain),
                f64::from(g.boundary_layer),
            ],
            LawConfig::Ndo { gains, .. } => vec![
                f64::from(gains.smc.lambda),
                f64::from(gains.smc.switching_gain),
                f64::from(gains.smc.boundary_layer),
                f64::from(gains.observer.gain),
            ],
        }
    }
}

/// A TOML float that reads back as exactly `x` in f32: the shortest decimal of the f32.
fn float(x: f32) -> toml::Value {
    toml::Value::Float(format!("{x}").parse().unwrap_or(f64::from(x)))
}

/// `value` as TOML (an enum of the core, through its serde names).
fn named<T: serde::Serialize>(value: T) -> toml::Value {
    toml::Value::try_from(value).unwrap_or_else(|e| toml::Value::String(e.to_string()))
}

/// A core gain type as its TOML table (its serde field names; `NdoSection` with its
/// `observer` sub-table), each f32 in its shortest form.
fn core_table<T: serde::Serialize>(gains: &T) -> toml::Table {
    let mut t = toml::Table::try_from(gains).unwrap_or_default();
    shortest_floats(&mut t);
    t
}

/// `law`'s gains as the table `[controller]` of a scenario holds them (field → value).
pub fn gains_table(law: &LawConfig) -> toml::Table {
    match law {
        LawConfig::Pi(p) => {
            let mut t = toml::Table::new();
            t.insert("bandwidth".into(), float(p.bandwidth));
            t.insert("mode".into(), named(p.mode));
            t
        }
        LawConfig::Smc(g) => core_table(g),
        LawConfig::Ndo { gains, .. } => core_table(gains),
    }
}

/// `estimator`'s tuned values as the table `[speed_estimator]` holds them.
pub fn estimator_table(estimator: &EstimatorParams) -> toml::Table {
    let mut t = toml::Table::new();
    t.insert("kind".into(), named(estimator.kind));
    t.insert("bandwidth".into(), float(estimator.bandwidth));
    t
}

/// The section `[controller]` of a scenario that sets `law`'s gains: a scenario file on
/// its own (every other section at its default), or a block to paste into one.
pub fn gains_toml(controller: Controller, law: &LawConfig, header: &str) -> String {
    setting_toml(controller, law, None, header)
}

/// [`gains_toml`], with a `[speed_estimator]` table (kind, bandwidth) when `estimator`
/// is given: the estimator tuned with the gains.
pub fn setting_toml(
    controller: Controller,
    law: &LawConfig,
    estimator: Option<&EstimatorParams>,
    header: &str,
) -> String {
    let mut doc = toml::Table::new();
    doc.insert(
        controller.name().into(),
        toml::Value::Table(gains_table(law)),
    );
    if let Some(e) = estimator {
        doc.insert(
            "speed_estimator".into(),
            toml::Value::Table(estimator_table(e)),
        );
    }
    let body = toml::to_string(&doc).unwrap_or_default();
    let comment: String = header.lines().map(|l| format!("# {l}\n")).collect();
    format!("{comment}{body}")
}
