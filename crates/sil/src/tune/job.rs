//! The `tune` command: the ensemble built, the normalising and scenario gains scored,
//! one Nelder–Mead search per weight on the tuning members, the winners scored on the
//! held-out members, and the files written (`gains.toml`, `tune.json`, `pareto.svg`).

use super::cost::{Constraints, Normaliser, score};
use super::ensemble::memo::Memo;
use super::ensemble::{Draw, Ensemble, Outcome};
use super::figure;
use super::optimise::{self, Settings};
pub use super::record::{COST_TEXT, Candidate, Step, TuneOutcome, TuneRecord, WeightRun};
use super::space::{Setting, Space, setting_toml};
pub use super::summary::{pareto_series, summary};
use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::progress;
use crate::scenario::{Scenario, ScenarioError, TuneSection};
use crate::verdict::error::VerdictError;
use crate::verdict::metrics::Metrics;
use std::cell::RefCell;
use std::path::PathBuf;
use std::sync::Mutex;

/// Cost added per squared ln unit that the search stepped outside the bounds (the run
/// itself uses the gains moved onto the bounds).
pub const BOUND_PENALTY: f64 = 10.0;

/// What to tune, and where to write it.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// The scenario file (`None`: the embedded reference scenario).
    pub scenario: Option<PathBuf>,
    /// The controller whose gains are tuned.
    pub controller: Controller,
    /// Overrides `tune.seed`.
    pub seed: Option<u64>,
    /// Overrides `tune.evaluations`.
    pub evaluations: Option<usize>,
    /// Overrides `tune.weights` when not empty.
    pub weights: Vec<f64>,
    /// Overrides `tune.noise_std_dev` with \[σ, σ\] \[rad/s\].
    pub noise_std_dev: Option<f64>,
    /// Output directory.
    pub out: PathBuf,
}

/// Why a tuning could not run or its files could not be written.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// The scenario or its `[tune]` section is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A run could not be made or scored.
    #[error(transparent)]
    Verdict(#[from] VerdictError),
    /// The normalising gains did not give finite, positive means on every member.
    #[error(
        "the scenario's smc_ndo gains (the cost's normaliser) do not give a finite, positive mean dev_rms and hf_u on the {0} members"
    )]
    Normaliser(&'static str),
    /// The search failed.
    #[error(transparent)]
    Optimise(#[from] optimise::OptimiseError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// tune.json could not be serialised.
    #[error("tune.json: {0}")]
    Json(String),
    /// The figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] figure::FigureError),
}

/// The section to tune with: `[tune]` (or its defaults) with `request`'s overrides, checked.
fn section(scenario: &Scenario, request: &Request) -> Result<TuneSection, ScenarioError> {
    let mut s = scenario.tune.clone().unwrap_or_default();
    if let Some(seed) = request.seed {
        s.seed = seed;
    }
    if let Some(n) = request.evaluations {
        s.evaluations = n;
    }
    if !request.weights.is_empty() {
        s.weights.clone_from(&request.weights);
    }
    if let Some(sigma) = request.noise_std_dev {
        s.noise_std_dev = [sigma, sigma];
    }
    s.validate(scenario.run.period_s, scenario.run.duration_s, |p| {
        scenario.robot(p).is_some()
    })
    .map_err(|e| scenario.locate(e))?;
    Ok(s)
}

fn metrics_of(outcomes: &[Outcome]) -> Vec<Option<Metrics>> {
    outcomes
        .iter()
        .map(|o| match o {
            Outcome::Ran(m) => Some(*m),
            Outcome::Rejected => None,
        })
        .collect()
}

/// Everything one tuning needs while it runs.
struct Context<'a> {
    ensemble: &'a Ensemble,
    /// Every set run so far: a repeated run is read back.
    memo: &'a Memo,
    space: &'a Space,
    constraints: Constraints,
    tuning: Normaliser,
    held_out: Normaliser,
}

impl Context<'_> {
    /// `setting` run on `set`.
    fn run(
        &self,
        set: std::ops::Range<usize>,
        setting: &Setting,
    ) -> Result<Vec<Outcome>, VerdictError> {
        self.memo.evaluate_set_with(
            self.ensemble,
            set,
            self.space.controller,
            &setting.law,
            setting.estimator.as_ref(),
        )
    }

    fn candidate(&self, setting: &Setting, weight: f64) -> Result<Candidate, VerdictError> {
        let t = self.run(self.ensemble.tuning_set(), setting)?;
        let h = self.run(self.ensemble.held_out_set(), setting)?;
        let gains = self
            .space
            .knobs
            .iter()
            .zip(self.space.setting_values(setting))
            .map(|(k, v)| (k.field.to_string(), v))
            .collect();
        Ok(Candidate {
            gains,
            tuning: score(&t, &self.tuning, weight, &self.constraints),
            held_out: score(&h, &self.held_out, weight, &self.constraints),
            tuning_metrics: metrics_of(&t),
            held_out_metrics: metrics_of(&h),
        })
    }

    /// One Nelder–Mead search for `weight` from the scenario's gains.
    fn search(
        &self,
        weight: f64,
        settings: &Settings,
        bar: &progress::ProgressBar,
    ) -> Result<(Vec<Step>, usize, Setting), TuneError> {
        let failure: Mutex<Option<VerdictError>> = Mutex::new(None);
        let steps: RefCell<Vec<Step>> = RefCell::new(Vec::new());
        let best = RefCell::new(f64::INFINITY);
        let cost = |x: &[f64]| {
            let (inside, moved) = self.space.project(x);
            let setting = self.space.setting(&inside);
            let outcomes = match self.run(self.ensemble.tuning_set(), &setting) {
                Ok(o) => o,
                Err(e) => {
                    if let Ok(mut f) = failure.lock() {
                        f.get_or_insert(e);
                    }
                    return 3.0 * super::cost::INFEASIBLE;
                }
            };
            let s = score(&outcomes, &self.tuning, weight, &self.constraints);
            let total = s.cost + BOUND_PENALTY * moved;
            steps.borrow_mut().push(Step {
                gains: self.space.setting_values(&setting),
                cost: total,
                feasible: s.feasible,
            });
            let mut b = best.borrow_mut();
            *b = b.min(total);
            bar.set_message(format!("w={weight} best {:.4}", *b));
            bar.inc(1);
            total
        };
        let history = optimise::minimise(&self.space.start(), settings, &cost)?;
        if let Some(e) = failure.into_inner().ok().flatten() {
            return Err(e.into());
        }
        let i = optimise::best(&history).unwrap_or(0);
        let (inside, _) = self.space.project(&history[i].0);
        Ok((steps.into_inner(), i, self.space.setting(&inside)))
    }
}

fn file_weight(w: f64) -> String {
    format!("{w}").replace('.', "p")
}

/// Runs the tuning `request` asks for and writes its files.
///
/// # Errors
/// An invalid scenario or `[tune]`, normalising gains without finite means, or a file
/// that cannot be written.
pub fn tune(request: &Request) -> Result<TuneOutcome, TuneError> {
    let scenario = match &request.scenario {
        Some(f) => Scenario::from_file(f)?,
        None => Scenario::reference()?,
    };
    let section = section(&scenario, request)?;
    let ensemble = Ensemble::new(&scenario, &section)?;
    let controller = request.controller;
    let space = Space::new(
        controller,
        ensemble.scenario_law(controller),
        &section.bounds,
    )
    .with_estimator(
        ensemble.estimator(),
        section
            .bounds
            .estimator_bandwidth_or_default(scenario.run.period_s),
    );
    let norm_law = ensemble.scenario_law(Controller::SmcNdo);
    if let Some(e) = ensemble.rejection(Controller::SmcNdo, &norm_law) {
        return Err(scenario.locate(e).into());
    }
    let spinner = progress::spinner("normaliser");
    let memo = Memo::default();
    let norm = |set, name| -> Result<Normaliser, TuneError> {
        let estimator = ensemble.estimator();
        let o = memo.evaluate_set_with(
            &ensemble,
            set,
            Controller::SmcNdo,
            &norm_law,
            estimator.as_ref(),
        )?;
        Normaliser::of(&o).ok_or(TuneError::Normaliser(name))
    };
    let ctx = Context {
        ensemble: &ensemble,
        memo: &memo,
        space: &space,
        constraints: Constraints {
            t_conv_max_s: section.t_conv_max_s,
            sat_frac_max: section.sat_frac_max,
        },
        tuning: norm(ensemble.tuning_set(), "tuning")?,
        held_out: norm(ensemble.held_out_set(), "held-out")?,
    };
    let first_weight = section.weights.first().copied().unwrap_or(1.0);
    let scenario_gains = ctx.candidate(&space.base_setting(), first_weight)?;
    spinner.finish_and_clear();
    if !scenario_gains.tuning.feasible {
        eprintln!(
            "ndo-smc-sil tune: warning: the search starts from infeasible gains (the \
             scenario's {}) on the tuning members: {}; it can only rank candidates by how \
             many members break a constraint (docs/tune.md, \"Cost\")",
            controller.name(),
            scenario_gains.tuning.reasons.describe(&ctx.constraints)
        );
    }
    let settings = Settings {
        evaluations: section.evaluations,
        ..Settings::default()
    };
    let bar = progress::bar((section.evaluations * section.weights.len()) as u64, "tune");
    std::fs::create_dir_all(&request.out).map_err(|source| OutputError {
        path: request.out.clone(),
        source,
    })?;
    let mut runs = Vec::new();
    for (k, &w) in section.weights.iter().enumerate() {
        let (history, best, setting) = ctx.search(w, &settings, &bar)?;
        let tuned = ctx.candidate(&setting, w)?;
        let gains_file = format!("gains_w{}.toml", file_weight(w));
        let header = format!(
            "{} gains tuned by `ndo-smc-sil tune` (weight w = {w}, seed {}, {} tuning members)\n\
             held-out: mean dev_rms {} m, mean hf_u {} N m (docs/tune.md)",
            controller.name(),
            section.seed,
            section.tuning_members,
            fmt_opt(tuned.held_out.dev_rms),
            fmt_opt(tuned.held_out.hf_u),
        );
        let estimator = setting.estimator.filter(|_| space.tunes_estimator());
        let text = setting_toml(controller, &setting.law, estimator.as_ref(), &header);
        write_atomic(&request.out.join(&gains_file), text.as_bytes())?;
        if k == 0 {
            write_atomic(&request.out.join("gains.toml"), text.as_bytes())?;
        }
        runs.push(WeightRun {
            weight: w,
            evaluations: history.len(),
            best_evaluation: best,
            tuned,
            gains_file,
            history,
        });
    }
    bar.finish_and_clear();
    let members =
        |r: std::ops::Range<usize>| -> Vec<Draw> { r.filter_map(|i| ensemble.draw(i)).collect() };
    let record = TuneRecord {
        controller,
        preset: ensemble.preset.clone(),
        seed: section.seed,
        knobs: space
            .knobs
            .iter()
            .map(|k| (k.field.to_string(), k.unit.to_string(), k.ln_bounds))
            .collect(),
        tuning_members: members(ensemble.tuning_set()),
        held_out_members: members(ensemble.held_out_set()),
        cost: COST_TEXT.into(),
        t_conv_max_s: section.t_conv_max_s,
        sat_frac_max: section.sat_frac_max,
        normaliser_tuning: ctx.tuning,
        normaliser_held_out: ctx.held_out,
        scenario_gains,
        weights: runs,
    };
    let json = serde_json::to_string_pretty(&record).map_err(|e| TuneError::Json(e.to_string()))?;
    write_atomic(&request.out.join("tune.json"), json.as_bytes())?;
    figure::write(
        &request.out.join("pareto.svg"),
        &format!(
            "{} tuned on {} members of {} (seed {})",
            controller.label(),
            section.tuning_members,
            ensemble.preset,
            section.seed
        ),
        &pareto_series(&record),
    )?;
    let summary = summary(&record, &ctx.constraints, &request.out);
    Ok(TuneOutcome { record, summary })
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x:.4e}"))
}
