//! Controller gains as a scenario writes them: the core's own gain types (through its
//! `serde` feature), plus the two tables that are a rule rather than gains (SMC-NDO's
//! flat table with its observer, and a PI tuned on a bandwidth).

use std::fmt;

use ndo_smc::{InertiaMode, ObserverGains, SmcGains};
use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

/// SMC-NDO gains: the core's sliding-mode gains in one flat table, plus `[observer]`
/// (`[smc_ndo]` and `[smc_ndo.observer]`).
///
/// The table is read key by key into the core's types (serde's `flatten` would let an
/// unknown key through, since it cannot be combined with `deny_unknown_fields`): a key
/// that is not a field of [`SmcGains`] is refused with its name and the known ones, and
/// a value of the wrong type with its path and line, so a gain added to the core is read
/// here with no change.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct NdoSection {
    /// The sliding-mode gains (spec §4: λ = 25 s⁻¹, K = 12 rad/s², Φ = 0.1 rad/s).
    #[serde(flatten)]
    pub smc: SmcGains,
    /// The observer (spec §4: l = 50 s⁻¹, exact discretisation).
    pub observer: ObserverGains,
}

impl NdoSection {
    /// The sliding-mode part.
    pub fn smc(&self) -> SmcGains {
        self.smc
    }
}

/// The key of the observer's sub-table.
const OBSERVER: &str = "observer";

impl<'de> Deserialize<'de> for NdoSection {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(SectionVisitor)
    }
}

struct SectionVisitor;

impl<'de> Visitor<'de> for SectionVisitor {
    type Value = NdoSection;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("the SMC-NDO gains table")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<NdoSection, A::Error> {
        // The core's defaults, as a table whose keys are exactly `SmcGains`'s fields.
        let mut smc = toml::Table::try_from(SmcGains::default()).map_err(de::Error::custom)?;
        let mut observer = ObserverGains::default();
        while let Some(key) = map.next_key::<String>()? {
            if key == OBSERVER {
                observer = map.next_value()?;
            } else if smc.contains_key(&key) {
                map.next_value_seed(Field {
                    table: &mut smc,
                    key: &key,
                })?;
            } else {
                let mut known: Vec<&str> = smc.keys().map(String::as_str).collect();
                known.push(OBSERVER);
                return Err(de::Error::custom(format!(
                    "unknown field `{key}`, expected one of {}",
                    known
                        .iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        let smc = SmcGains::deserialize(toml::Value::Table(smc)).map_err(de::Error::custom)?;
        Ok(NdoSection { smc, observer })
    }
}

/// One key of the sliding-mode table: its value replaces the default and must still
/// give an [`SmcGains`] (so a wrong type fails while the path and line are this key's).
struct Field<'a> {
    table: &'a mut toml::Table,
    key: &'a str,
}

impl<'de> DeserializeSeed<'de> for Field<'_> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<(), D::Error> {
        let value = toml::Value::deserialize(deserializer)?;
        let mut trial = self.table.clone();
        trial.insert(self.key.to_owned(), value.clone());
        SmcGains::deserialize(toml::Value::Table(trial))
            .map_err(|e| de::Error::custom(e.message()))?;
        self.table.insert(self.key.to_owned(), value);
        Ok(())
    }
}

/// PI tuning: k_p = bandwidth·J, k_i = k_p·bandwidth/4 with J the inertia of `mode`
/// (the core's `PiGains::tuned_on_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PiSection {
    /// Closed-loop bandwidth \[rad/s\] (spec: 25).
    pub bandwidth: f32,
    /// Inertia the tuning is matched to.
    pub mode: InertiaMode,
}

impl Default for PiSection {
    fn default() -> Self {
        Self::yaw()
    }
}

impl PiSection {
    /// `pid` of spec §4: bandwidth 25 on the yaw mode.
    pub fn yaw() -> Self {
        Self {
            bandwidth: 25.0,
            mode: InertiaMode::Yaw,
        }
    }

    /// `pid_fwd` of spec §4: bandwidth 25 on the forward mode.
    pub fn forward() -> Self {
        Self {
            bandwidth: 25.0,
            mode: InertiaMode::Forward,
        }
    }
}

/// One controller's velocity law with its gains, as chosen by the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawConfig {
    /// PI per wheel.
    Pi(PiSection),
    /// Sliding mode without observer.
    Smc(SmcGains),
    /// Sliding mode with observer, in f32 or Q16.16.
    Ndo {
        /// The gains.
        gains: NdoSection,
        /// Run the law in Q16.16 fixed point.
        fixed_point: bool,
    },
}

impl LawConfig {
    /// The same law with switching gain `k` \[rad/s²\] (PI laws are returned unchanged).
    pub fn with_switching_gain(mut self, k: f32) -> Self {
        match &mut self {
            LawConfig::Pi(_) => {}
            LawConfig::Smc(g) => g.switching_gain = k,
            LawConfig::Ndo { gains, .. } => gains.smc.switching_gain = k,
        }
        self
    }
}
