//! The reference scenario of the spec as `Scenario::default()`, with the reasons of its
//! known deviations.

use std::collections::BTreeMap;

use ndo_smc::{KanayamaGains, SmcGains};

use super::{
    BudgetSection, FirmwareSection, InitialState, KnownDeviation, NdoSection, Origin,
    OutputsSection, PiSection, PlantSection, ReferenceSection, RunSection, Scenario, SoakSection,
    StudiesSection, faults,
};
use crate::controller::Controller;

/// Why `pid_fwd` misses the spec's band on `paper-figures` (the reference scenario's one
/// known deviation; `scenarios/paper.toml` carries the same text).
const PID_FWD_REASON: &str = "the forward-tuned PI inside the Kanayama loop is unstable on \
    this preset (Routh check in docs/results.md): a saturated limit cycle of 0.1-0.9 m, not a \
    steady offset; an independent implementation of the spec (tools/crosscheck) finds the same";

/// Why SMC-NDO misses the permanent brown-out on `paper-figures` (a known deviation).
const BROWNOUT_REASON: &str = "at half the torque limit (1.5 N m) the actuator cannot give what the terrain of \
    paper-figures demands in the second pass through the very rough sector (t = 31-37 s; the \
    fault-free run commands up to 1.99 N m there): about 1800 commands are clipped and the \
    deviation peaks at 29 mm at t = 35.2 s, under 5 mm for good only ~21 s after the onset; \
    pid (343 mm) and smc fail too, while paper-table (r = 0.03 m, at most 1.3 N m needed), \
    the same brown-out for 2 s, and a 20 s run that ends before that pass all pass";

/// Why the soak's max-deviation check fails for SMC-NDO (a known deviation).
const SOAK_MAX_REASON: &str = "the last 10-min window's largest deviation is 1.6x the \
    first's (paper-figures 0.64 vs 0.40 mm, paper-table 0.46 vs 0.29 mm: the same noise streams), \
    beyond the 1.5x stated beforehand; the six window maxima show no trend, the RMS stays within \
    5 % in every window and every other check holds, other seeds give 0.30-0.59 mm maxima in no \
    order and pass, and wrapping the heading before the f32 conversion leaves it unchanged: one \
    window's extreme of this noise realisation, not drift (docs/results.md)";

impl Default for Scenario {
    /// The reference scenario of spec §2–5.
    fn default() -> Self {
        Self {
            presets: vec!["paper-figures".into(), "paper-table".into()],
            controllers: Controller::ALL.to_vec(),
            run: RunSection::default(),
            reference: ReferenceSection::default(),
            initial: Some(InitialState::default()),
            outer_loop: KanayamaGains::paper(),
            smc: SmcGains::paper(),
            smc_ndo: NdoSection::default(),
            smc_ndo_fixed: NdoSection::default(),
            pid: PiSection::yaw(),
            pid_fwd: PiSection::forward(),
            robots: BTreeMap::new(),
            plant: PlantSection::default(),
            speed_estimator: None,
            outputs: OutputsSection::default(),
            budget: BudgetSection::default(),
            studies: Some(StudiesSection::default()),
            paper_claims: true,
            criteria: Vec::new(),
            known_deviations: vec![
                KnownDeviation {
                    preset: "paper-figures".into(),
                    claim: "pid_fwd_steady_deviation_order_0_1m".into(),
                    reason: PID_FWD_REASON.into(),
                },
                KnownDeviation {
                    preset: "paper-figures".into(),
                    claim: "fault.brownout".into(),
                    reason: BROWNOUT_REASON.into(),
                },
                KnownDeviation {
                    preset: "paper-figures".into(),
                    claim: "soak.deviation_max".into(),
                    reason: SOAK_MAX_REASON.into(),
                },
                KnownDeviation {
                    preset: "paper-table".into(),
                    claim: "soak.deviation_max".into(),
                    reason: SOAK_MAX_REASON.into(),
                },
            ],
            faults: faults::reference_cases(),
            fault_controllers: vec![Controller::Pid, Controller::Smc, Controller::SmcNdo],
            soak: Some(SoakSection::default()),
            firmware: FirmwareSection::default(),
            tune: None,
            origin: Origin::default(),
        }
    }
}
