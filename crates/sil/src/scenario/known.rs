//! `known_deviations`: findings the scenario expects to fail, each with its reason.

/// A finding the scenario expects to fail on one preset, and why (a finding, not a
/// tolerance: the report still shows it as failing, with this reason).
#[derive(Debug, Clone, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct KnownDeviation {
    /// Preset the finding fails on.
    pub preset: String,
    /// The finding's id: a claim id, `fault.<case>`, `soak.<check>` or `agreement.<check>`.
    pub claim: String,
    /// Why it fails, where the evidence is.
    pub reason: String,
}
