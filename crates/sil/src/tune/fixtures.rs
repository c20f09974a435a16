//! The small ensembles and tune requests the tuner's and the evaluation's tests share.

use super::job::Request;
use crate::controller::Controller;
use std::path::Path;

/// A scenario of `tuning` + `held_out` members of 6 s runs on the paper-figures robot,
/// on a circle and a lemniscate; `tune_lines` (each ending in a newline) go in `[tune]`.
pub(crate) fn small_ensemble(tuning: usize, held_out: usize, tune_lines: &str) -> String {
    format!(
        "presets = [\"paper-figures\"]\n[tune]\ntuning_members = {tuning}\n\
         held_out_members = {held_out}\nduration_s = 6.0\n{tune_lines}\
         [[tune.paths]]\nkind = \"circle\"\n[[tune.paths]]\nkind = \"lemniscate\"\n"
    )
}

/// `tune` of `smc_ndo` on `scenario` with its own `[tune]` settings, written to `out`.
pub(crate) fn tune_request(scenario: &Path, out: &Path) -> Request {
    Request {
        scenario: Some(scenario.to_path_buf()),
        controller: Controller::SmcNdo,
        seed: None,
        evaluations: None,
        weights: Vec::new(),
        noise_std_dev: None,
        out: out.to_path_buf(),
    }
}
