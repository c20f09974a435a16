//! Faults in the loop: what a scenario's `[[faults]]` entries say, checked before anything runs.
//!
//! Each entry is one fault case, run on its own (one fault per closed-loop run) for every
//! fault controller on every preset (`verdict::faults`); the injection itself is
//! `sim::inject`. Field meanings per kind: `docs/sil.md`, *Faults*.

use super::ScenarioError;
use serde::{Deserialize, Serialize};

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// The speed reading freezes at its last value for `duration_s`.
    EncoderFreeze,
    /// The speed reading is 0 for `duration_s`.
    EncoderZero,
    /// One sample at `start_s` is off by `magnitude` \[rad/s\] (a count jump).
    EncoderGlitch,
    /// μ_rr and c_v under the wheel scaled by `magnitude` \[-\] for `duration_s`.
    TractionLoss,
    /// The actuator delivers at most `magnitude` × its torque limit (brown-out); the
    /// controller is not told. To the end of the run unless `duration_s` is given.
    TorqueLimit,
    /// Plant mass and yaw inertia × `magnitude` \[-\] from `start_s` (to the end unless
    /// `duration_s` is given); the controller keeps its nominal model.
    Payload,
    /// White speed noise whose σ ramps linearly from 0 to `magnitude` \[rad/s\] over
    /// `duration_s`, then stays at `magnitude` to the end of the run.
    NoiseRamp,
    /// The controller is not called for `duration_s` (default: one period); the previous
    /// torque is applied again.
    Overrun,
}

impl FaultKind {
    /// The snake_case name used in the scenario and the report.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::EncoderFreeze => "encoder_freeze",
            FaultKind::EncoderZero => "encoder_zero",
            FaultKind::EncoderGlitch => "encoder_glitch",
            FaultKind::TractionLoss => "traction_loss",
            FaultKind::TorqueLimit => "torque_limit",
            FaultKind::Payload => "payload",
            FaultKind::NoiseRamp => "noise_ramp",
            FaultKind::Overrun => "overrun",
        }
    }

    /// Whether `duration_s` is required (`Some(true)`), optional (`Some(false)`) or not
    /// allowed (`None`).
    fn duration_rule(self) -> Option<bool> {
        match self {
            FaultKind::EncoderFreeze
            | FaultKind::EncoderZero
            | FaultKind::TractionLoss
            | FaultKind::NoiseRamp => Some(true),
            FaultKind::TorqueLimit | FaultKind::Payload | FaultKind::Overrun => Some(false),
            FaultKind::EncoderGlitch => None,
        }
    }

    /// Whether the kind reads `magnitude`, and the smallest value it accepts.
    fn magnitude_rule(self) -> Option<Bound> {
        match self {
            FaultKind::EncoderFreeze | FaultKind::EncoderZero | FaultKind::Overrun => None,
            FaultKind::EncoderGlitch => Some(Bound::Any),
            FaultKind::TractionLoss | FaultKind::NoiseRamp => Some(Bound::NonNegative),
            FaultKind::TorqueLimit | FaultKind::Payload => Some(Bound::Positive),
        }
    }

    /// Whether the kind acts on a chosen wheel.
    fn per_wheel(self) -> bool {
        matches!(
            self,
            FaultKind::EncoderFreeze
                | FaultKind::EncoderZero
                | FaultKind::EncoderGlitch
                | FaultKind::TractionLoss
                | FaultKind::NoiseRamp
        )
    }
}

#[derive(Clone, Copy)]
enum Bound {
    Any,
    NonNegative,
    Positive,
}

/// Which wheel a per-wheel fault hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultWheel {
    /// Right wheel (index 0).
    Right,
    /// Left wheel (index 1).
    Left,
    /// Both wheels.
    #[default]
    Both,
}

impl FaultWheel {
    /// Whether wheel `i` (0 = right) is hit.
    pub fn hits(self, i: usize) -> bool {
        match self {
            FaultWheel::Right => i == 0,
            FaultWheel::Left => i == 1,
            FaultWheel::Both => true,
        }
    }

    /// The snake_case name.
    pub fn name(self) -> &'static str {
        match self {
            FaultWheel::Right => "right",
            FaultWheel::Left => "left",
            FaultWheel::Both => "both",
        }
    }
}

/// One `[[faults]]` entry: a fault case and its pass criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Name of the case in the report (unique).
    pub name: String,
    /// What goes wrong.
    pub kind: FaultKind,
    /// When it starts \[s\].
    pub start_s: f64,
    /// How long it lasts \[s\]; required, optional or not allowed per kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// The wheel hit (per-wheel kinds only; default both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<FaultWheel>,
    /// Size of the fault, unit per kind (see [`FaultKind`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnitude: Option<f64>,
    /// Pass criterion: the deviation is back under the limit within this time after the
    /// fault ends, and stays under it to the end of the run \[s\].
    pub recovery_s: f64,
    /// Seed of the noise stream (`noise_ramp` only; default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// A fault case turned into control periods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultTiming {
    /// First period of the fault.
    pub start_k: usize,
    /// First period after the fault (the ramp for `noise_ramp`; the onset for a fault that
    /// lasts to the end of the run).
    pub end_k: usize,
    /// Whether the fault stays until the end of the run.
    pub to_the_end: bool,
}

/// Whole periods in `s` seconds at period `period_s`.
fn periods(s: f64, period_s: f64) -> usize {
    (s / period_s).round() as usize
}

impl FaultSpec {
    /// The wheel hit (both when not given).
    pub fn wheel(&self) -> FaultWheel {
        self.wheel.unwrap_or_default()
    }

    /// The magnitude, or `default` when not given.
    pub fn magnitude_or(&self, default: f64) -> f64 {
        self.magnitude.unwrap_or(default)
    }

    /// The fault's periods at control period `period_s` \[s\] (validated specs only).
    pub fn timing(&self, period_s: f64) -> FaultTiming {
        let start_k = periods(self.start_s, period_s);
        let (length, to_the_end) = match (self.kind, self.duration_s) {
            (FaultKind::EncoderGlitch, _) => (1, false),
            (FaultKind::Overrun, None) => (1, false),
            (FaultKind::NoiseRamp, Some(d)) => (periods(d, period_s), true),
            (_, Some(d)) => (periods(d, period_s), false),
            (_, None) => (0, true),
        };
        FaultTiming {
            start_k,
            end_k: start_k.saturating_add(length),
            to_the_end,
        }
    }

    /// Checks the entry as `faults[index]` for a run of `duration_s` at `period_s` \[s\].
    pub fn validate(
        &self,
        index: usize,
        duration_s: f64,
        period_s: f64,
    ) -> Result<(), ScenarioError> {
        let path = |field: &str| format!("faults[{index}].{field}");
        let err = |field: &str, message: String| Err(ScenarioError::new(path(field), message));
        let kind = self.kind.name();
        if self.name.trim().is_empty() {
            return err("name", "must name the case".into());
        }
        if !(self.start_s.is_finite() && self.start_s >= period_s) {
            return err(
                "start_s",
                format!("must be a finite time >= one period ({period_s} s)"),
            );
        }
        // Before anything counts periods: a start or length beyond the run would
        // overflow the period count (found by fuzzing the scenario parser).
        if self.start_s > duration_s {
            return err(
                "start_s",
                format!("is after the run's end ({duration_s} s)"),
            );
        }
        if self.duration_s.is_some_and(|d| d > duration_s) {
            return err(
                "duration_s",
                format!("is longer than the run ({duration_s} s)"),
            );
        }
        match (self.kind.duration_rule(), self.duration_s) {
            (None, Some(_)) => {
                return err("duration_s", format!("not used by {kind} (one period)"));
            }
            (Some(true), None) => return err("duration_s", format!("required for {kind}")),
            (_, Some(d)) if !(d.is_finite() && d >= period_s) => {
                return err(
                    "duration_s",
                    format!("must be a finite time >= one period ({period_s} s)"),
                );
            }
            _ => {}
        }
        match (self.kind.magnitude_rule(), self.magnitude) {
            (None, Some(_)) => return err("magnitude", format!("not used by {kind}")),
            (Some(_), None) => return err("magnitude", format!("required for {kind}")),
            (Some(bound), Some(m)) => {
                let ok = m.is_finite()
                    && match bound {
                        Bound::Any => true,
                        Bound::NonNegative => m >= 0.0,
                        Bound::Positive => m > 0.0,
                    };
                if !ok {
                    let what = match bound {
                        Bound::Any => "a finite number",
                        Bound::NonNegative => "a finite number >= 0",
                        Bound::Positive => "a finite number > 0",
                    };
                    return err("magnitude", format!("must be {what}"));
                }
            }
            (None, None) => {}
        }
        if self.wheel.is_some() && !self.kind.per_wheel() {
            return err(
                "wheel",
                format!("not used by {kind} (it acts on the whole robot)"),
            );
        }
        if self.seed.is_some() && self.kind != FaultKind::NoiseRamp {
            return err("seed", format!("only used by noise_ramp, not {kind}"));
        }
        if !(self.recovery_s.is_finite() && self.recovery_s >= 0.0) {
            return err("recovery_s", "must be a finite time >= 0".into());
        }
        let end = self.timing(period_s).end_k as f64 * period_s;
        if end + self.recovery_s > duration_s + 1e-9 {
            return err(
                "recovery_s",
                format!(
                    "the fault ends at {end} s; + recovery_s = {} s is past the run's end ({duration_s} s)",
                    end + self.recovery_s
                ),
            );
        }
        Ok(())
    }
}

/// The reference scenario's fault cases, also written in `scenarios/paper.toml`:
/// injected at t = 15 s (the payload at 20 s), each with the recovery time it must meet,
/// chosen before the runs from the fault's physics (docs/sil.md, *Faults*).
pub fn reference_cases() -> Vec<FaultSpec> {
    use FaultKind as K;
    use FaultWheel as W;
    // One row per case, as a table reads: name, kind, start [s], duration [s], wheel,
    // magnitude, recovery [s].
    type Row = (
        &'static str,
        K,
        f64,
        Option<f64>,
        Option<W>,
        Option<f64>,
        f64,
    );
    #[rustfmt::skip]
    const ROWS: [Row; 10] = [
        ("dropout_frozen", K::EncoderFreeze, 15.0, Some(0.05), Some(W::Both), None, 1.0),
        ("dropout_zero", K::EncoderZero, 15.0, Some(0.05), Some(W::Both), None, 1.0),
        ("glitch_absurd", K::EncoderGlitch, 15.0, None, Some(W::Right), Some(1000.0), 1.0),
        ("glitch_plausible", K::EncoderGlitch, 15.0, None, Some(W::Right), Some(300.0), 1.0),
        ("traction_loss", K::TractionLoss, 15.0, Some(1.0), Some(W::Right), Some(0.1), 2.0),
        ("brownout", K::TorqueLimit, 15.0, None, None, Some(0.5), 2.0),
        ("brownout_2s", K::TorqueLimit, 15.0, Some(2.0), None, Some(0.5), 2.0),
        ("payload", K::Payload, 20.0, None, None, Some(1.5), 2.0),
        ("noise_ramp", K::NoiseRamp, 15.0, Some(10.0), Some(W::Both), Some(0.02), 2.0),
        ("overrun", K::Overrun, 15.0, None, None, None, 0.5),
    ];
    let spec = |&(name, kind, start_s, duration_s, wheel, magnitude, recovery_s): &Row| FaultSpec {
        name: name.into(),
        kind,
        start_s,
        duration_s,
        wheel,
        magnitude,
        recovery_s,
        seed: None,
    };
    ROWS.iter().map(spec).collect()
}

/// Checks every entry and that the names are unique.
pub fn validate_all(
    faults: &[FaultSpec],
    duration_s: f64,
    period_s: f64,
) -> Result<(), ScenarioError> {
    for (i, f) in faults.iter().enumerate() {
        f.validate(i, duration_s, period_s)?;
        if faults[..i].iter().any(|g| g.name == f.name) {
            return Err(ScenarioError::new(
                format!("faults[{i}].name"),
                format!("`{}` is used twice", f.name),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
