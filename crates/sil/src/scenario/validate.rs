//! Range checks of a parsed scenario, before anything runs; errors name the field path.
//! The controllers' own builders run when the scenario becomes a plan (`plan`), and the
//! known deviations are checked against the ids the verdicts declare (`verdict`).

use super::check::{Check, err, finite};
use super::{METRICS_WINDOW_START_S, Scenario, ScenarioError};

/// Most periods a run may have: 10⁶ (1 000 s at 1 ms). A scenario's runs keep their
/// traces in memory, and beyond this a scenario would exhaust it (and abort) instead of
/// being rejected here.
const MAX_RUN_PERIODS: f64 = 1.0e6;

fn positive(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(err(path, "must be > 0"))
    }
}

fn non_negative(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(err(path, "must be >= 0"))
    }
}

fn range(path: &str, [lo, hi]: [f64; 2], min: f64) -> Check {
    finite(&format!("{path}[0]"), lo)?;
    finite(&format!("{path}[1]"), hi)?;
    if lo < min {
        return Err(err(format!("{path}[0]"), format!("must be >= {min}")));
    }
    if lo > hi {
        return Err(err(path, "lower bound above upper bound"));
    }
    Ok(())
}

/// The table of robot preset `preset`.
pub(crate) fn robots_table(preset: &str) -> String {
    format!("robots.{preset}")
}

impl Scenario {
    /// Checks every field; the error names the first offending one by its path.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.validate_selection()?;
        self.validate_run()?;
        self.validate_presets()?;
        self.validate_extras()?;
        self.validate_estimator()?;
        super::faults::validate_all(&self.faults, self.run.duration_s, self.run.period_s)?;
        if let Some(t) = &self.tune {
            t.validate(self.run.period_s, self.run.duration_s, |p| {
                self.robot(p).is_some()
            })?;
        }
        self.validate_soak()
    }

    fn validate_soak(&self) -> Check {
        for (i, c) in self.fault_controllers.iter().enumerate() {
            if self.fault_controllers[..i].contains(c) {
                return Err(err(
                    format!("fault_controllers[{i}]"),
                    format!("`{c}` is listed twice"),
                ));
            }
        }
        let Some(s) = &self.soak else {
            return Ok(());
        };
        let period = self.run.period_s;
        positive("soak.window_s", s.window_s)?;
        let window = METRICS_WINDOW_START_S;
        if s.window_s < window + 2.0 * period {
            return Err(err(
                "soak.window_s",
                format!("must reach past the {window} s start transient by two periods"),
            ));
        }
        let whole = |x: f64| (x - x.round()).abs() <= 1e-6;
        if !whole(s.window_s / period) {
            return Err(err("soak.window_s", "must be a whole number of periods"));
        }
        positive("soak.duration_s", s.duration_s)?;
        let windows = s.duration_s / s.window_s;
        if !whole(windows) || windows < 2.0 - 1e-9 || s.duration_s / period > 1e10 {
            return Err(err(
                "soak.duration_s",
                format!(
                    "must be a whole number (>= 2) of soak.window_s = {} s windows",
                    s.window_s
                ),
            ));
        }
        non_negative("soak.noise_std_dev", s.noise_std_dev)?;
        if s.controllers.is_empty() {
            return Err(err("soak.controllers", "must name at least one controller"));
        }
        for (i, c) in s.controllers.iter().enumerate() {
            if s.controllers[..i].contains(c) {
                return Err(err(
                    format!("soak.controllers[{i}]"),
                    format!("`{c}` is listed twice"),
                ));
            }
        }
        Ok(())
    }

    fn validate_selection(&self) -> Check {
        if self.presets.is_empty() {
            return Err(err("presets", "must name at least one robot preset"));
        }
        for (i, p) in self.presets.iter().enumerate() {
            if self.robot(p).is_none() {
                return Err(err(
                    format!("presets[{i}]"),
                    format!(
                        "unknown preset `{p}`: define [robots.{p}] or use paper-figures / paper-table"
                    ),
                ));
            }
            if self.presets[..i].contains(p) {
                return Err(err(
                    format!("presets[{i}]"),
                    format!("`{p}` is listed twice"),
                ));
            }
        }
        if self.controllers.is_empty() {
            return Err(err("controllers", "must name at least one controller"));
        }
        for (i, c) in self.controllers.iter().enumerate() {
            if self.controllers[..i].contains(c) {
                return Err(err(
                    format!("controllers[{i}]"),
                    format!("`{c}` is listed twice"),
                ));
            }
        }
        Ok(())
    }

    fn validate_run(&self) -> Check {
        let run = &self.run;
        positive("run.period_s", run.period_s)?;
        positive("run.duration_s", run.duration_s)?;
        let steps = run.duration_s / run.period_s;
        if steps > MAX_RUN_PERIODS {
            return Err(err(
                "run.duration_s",
                format!(
                    "{steps:.0} periods is more than the {MAX_RUN_PERIODS:.0} a run may have \
                     (every run's trace is kept in memory, ~250 B per period); \
                     for long runs use [soak], which streams"
                ),
            ));
        }
        if (steps - steps.round()).abs() > 1e-6 {
            return Err(err(
                "run.duration_s",
                format!(
                    "must be a whole number of periods (got {steps} periods of {} s)",
                    run.period_s
                ),
            ));
        }
        let window = METRICS_WINDOW_START_S;
        if run.duration_s < window + 2.0 * run.period_s {
            return Err(err(
                "run.duration_s",
                format!("must reach past the {window} s metrics window by two periods"),
            ));
        }
        self.reference.validate()?;
        let Some(x0) = &self.initial else {
            return Ok(());
        };
        finite("initial.x", x0.x)?;
        finite("initial.y", x0.y)?;
        finite("initial.theta", x0.theta)?;
        finite("initial.w[0]", x0.w[0])?;
        finite("initial.w[1]", x0.w[1])
    }

    fn validate_presets(&self) -> Check {
        for preset in &self.presets {
            let Some(plant) = self.plant_config(preset) else {
                continue; // cannot happen: checked by validate_selection
            };
            plant.validate().map_err(|e| {
                let path = match e.path.strip_prefix("robot") {
                    Some(rest) if rest.is_empty() || rest.starts_with('.') => {
                        format!("{}{rest}", robots_table(preset))
                    }
                    _ => format!("plant.{}", e.path),
                };
                err(path, e.message)
            })?;
        }
        Ok(())
    }

    /// The estimator reads counts: without an encoder there are none. Its bandwidth is
    /// the core's to check (`plan`), against the period.
    fn validate_estimator(&self) -> Check {
        if self.speed_estimator.is_some() && self.plant.sensor.encoder.is_none() {
            return Err(err(
                "speed_estimator",
                "estimates speed from encoder counts, but the plant has no encoder: \
                 add [plant.sensor.encoder] counts_per_rev = N, or remove this table",
            ));
        }
        Ok(())
    }

    fn validate_extras(&self) -> Check {
        let b = &self.budget;
        positive("budget.cpu_clock_hz", b.cpu_clock_hz)?;
        positive("budget.step_share", b.step_share)?;
        if b.step_share > 1.0 {
            return Err(err(
                "budget.step_share",
                "must be <= 1 (a share of the period)",
            ));
        }
        let Some(s) = &self.studies else {
            return Ok(());
        };
        non_negative("studies.noise_std_dev", s.noise_std_dev)?;
        positive("studies.target_dev_rms", s.target_dev_rms)?;
        positive(
            "studies.max_switching_gain",
            f64::from(s.max_switching_gain),
        )?;
        let w = &s.sweep;
        range(
            "studies.sweep.mass_factor",
            w.mass_factor,
            f64::MIN_POSITIVE,
        )?;
        range(
            "studies.sweep.inertia_factor",
            w.inertia_factor,
            f64::MIN_POSITIVE,
        )?;
        range("studies.sweep.noise_std_dev", w.noise_std_dev, 0.0)?;
        positive("studies.sweep.dev_max_limit", w.dev_max_limit)
    }
}
