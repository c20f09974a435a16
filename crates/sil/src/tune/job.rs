//! The `tune` command: the ensemble built, the normalising and scenario gains scored,
//! one Nelder–Mead search per weight on the tuning members, the winners scored on the
//! held-out members, and the files written (`gains.toml`, `tune.json`, `pareto.svg`).

use super::cost::{Constraints, Normaliser, Score, score};
use super::ensemble::{Draw, Ensemble, Outcome};
use super::figure::{self, Marker, Point, Series};
use super::optimise::{self, Settings};
use super::space::{Setting, Space, setting_toml};
use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::progress;
use crate::scenario::{Scenario, ScenarioError, TuneSection};
use crate::verdict::error::VerdictError;
use crate::verdict::metrics::Metrics;
use serde::Serialize;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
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

/// One set of gains with its scores and per-member metrics on both sets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// The varied gains by scenario field, in their units.
    pub gains: BTreeMap<String, f64>,
    /// Score on the tuning members (normalised by the tuning members' means).
    pub tuning: Score,
    /// Score on the held-out members (normalised by the held-out members' means).
    pub held_out: Score,
    /// Per tuning member, its metrics (`None`: the core rejected the gains).
    pub tuning_metrics: Vec<Option<Metrics>>,
    /// Per held-out member, its metrics.
    pub held_out_metrics: Vec<Option<Metrics>>,
}

/// One evaluation of a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    /// The gains run (moved onto the bounds), in the space's order.
    pub gains: Vec<f64>,
    /// The cost the search saw (with the bound penalty).
    pub cost: f64,
    /// Every tuning member met every constraint.
    pub feasible: bool,
}

/// The search for one weight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeightRun {
    /// w.
    pub weight: f64,
    /// Evaluations taken.
    pub evaluations: usize,
    /// Which evaluation was best (0-based).
    pub best_evaluation: usize,
    /// The best gains.
    pub tuned: Candidate,
    /// Its gains file in the output directory.
    pub gains_file: String,
    /// Every evaluation in order.
    pub history: Vec<Step>,
}

/// tune.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneRecord {
    /// The controller tuned.
    pub controller: Controller,
    /// The robot preset.
    pub preset: String,
    /// The `[tune]` seed of the draws.
    pub seed: u64,
    /// The varied gains' fields, units and ln bounds, in vector order.
    pub knobs: Vec<(String, String, [f64; 2])>,
    /// The tuning members' draws.
    pub tuning_members: Vec<Draw>,
    /// The held-out members' draws.
    pub held_out_members: Vec<Draw>,
    /// The cost's definition.
    pub cost: String,
    /// The largest t_conv allowed \[s\].
    pub t_conv_max_s: f64,
    /// The largest sat_frac allowed \[1\].
    pub sat_frac_max: f64,
    /// D and H on the tuning members.
    pub normaliser_tuning: Normaliser,
    /// D and H on the held-out members.
    pub normaliser_held_out: Normaliser,
    /// The scenario's own gains of the controller (the paper's in `scenarios/paper.toml`).
    pub scenario_gains: Candidate,
    /// One search per weight.
    pub weights: Vec<WeightRun>,
}

/// What the command did, for the terminal.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneOutcome {
    /// Everything written to tune.json.
    pub record: TuneRecord,
    /// The summary table.
    pub summary: String,
}

/// The cost's definition, as written to tune.json and `docs/tune.md`.
pub const COST_TEXT: &str = "J = mean dev_rms / D + w * mean hf_u / H over the members, D and H the same means for the scenario's smc_ndo gains on the same members; infeasible (a core builder rejects the gains, a non-finite metric, sat_frac > sat_frac_max for t >= 5 s, or t_conv missing or > t_conv_max_s on any member): 100 * (1 + share of members violating), rejected 200; feasible J capped at 100; plus 10 per squared ln unit outside the bounds";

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
        self.ensemble.evaluate_set_with(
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
    let norm = |set, name| -> Result<Normaliser, TuneError> {
        let o = ensemble.evaluate_set(set, Controller::SmcNdo, &norm_law)?;
        Normaliser::of(&o).ok_or(TuneError::Normaliser(name))
    };
    let ctx = Context {
        ensemble: &ensemble,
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

/// The figure's series: the tuned gains (one point per weight) and the scenario's gains.
pub fn pareto_series(r: &TuneRecord) -> Vec<Series> {
    let c = crate::report::plots::color(r.controller);
    let rgb = (c.0, c.1, c.2);
    let point = |s: &Score, label: String| Point {
        hf_u: s.hf_u.unwrap_or(f64::NAN),
        dev_rms: s.dev_rms.unwrap_or(f64::NAN),
        label,
    };
    vec![
        Series {
            label: format!("{} tuned (one point per weight w)", r.controller.label()),
            rgb,
            marker: Marker::Tuned,
            points: r
                .weights
                .iter()
                .map(|w| point(&w.tuned.held_out, format!("w = {}", w.weight)))
                .collect(),
        },
        Series {
            label: format!("{} with the scenario's gains", r.controller.label()),
            rgb,
            marker: Marker::Scenario,
            points: vec![point(&r.scenario_gains.held_out, "scenario gains".into())],
        },
    ]
}

/// The terminal summary: scenario and tuned gains on both sets, held-out first.
pub fn summary(r: &TuneRecord, constraints: &Constraints, out: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "tune {} on {} ({} tuning, {} held-out members, seed {})",
        r.controller,
        r.preset,
        r.tuning_members.len(),
        r.held_out_members.len(),
        r.seed
    );
    let _ = writeln!(
        s,
        "{:<18} {:>12} {:>12} {:>10} {:>9} | {:>12} {:>12} {:>10} {:>9}",
        "gains",
        "held dev mm",
        "held hf_u",
        "held cost",
        "feasible",
        "tune dev mm",
        "tune hf_u",
        "tune cost",
        "feasible"
    );
    let row = |s: &mut String, name: &str, c: &Candidate| {
        let mm = |v: Option<f64>| v.map_or("—".into(), |x| format!("{:.4}", x * 1e3));
        let nm = |v: Option<f64>| v.map_or("—".into(), |x| format!("{x:.4}"));
        let _ = writeln!(
            s,
            "{name:<18} {:>12} {:>12} {:>10.4} {:>9} | {:>12} {:>12} {:>10.4} {:>9}",
            mm(c.held_out.dev_rms),
            nm(c.held_out.hf_u),
            c.held_out.cost,
            c.held_out.feasible,
            mm(c.tuning.dev_rms),
            nm(c.tuning.hf_u),
            c.tuning.cost,
            c.tuning.feasible
        );
    };
    row(&mut s, "scenario", &r.scenario_gains);
    for w in &r.weights {
        row(&mut s, &format!("tuned w = {}", w.weight), &w.tuned);
    }
    let mut why = |name: &str, c: &Candidate| {
        for (set, score) in [("held-out", &c.held_out), ("tuning", &c.tuning)] {
            if !score.feasible {
                let _ = writeln!(
                    s,
                    "{name} infeasible on the {set} members: {}",
                    score.reasons.describe(constraints)
                );
            }
        }
    };
    why("scenario", &r.scenario_gains);
    for w in &r.weights {
        why(&format!("tuned w = {}", w.weight), &w.tuned);
    }
    for w in &r.weights {
        let gains: Vec<String> = w
            .tuned
            .gains
            .iter()
            .map(|(k, v)| format!("{k} = {v:.5}"))
            .collect();
        let _ = writeln!(
            s,
            "w = {}: {} ({} evaluations, best #{})",
            w.weight,
            gains.join(", "),
            w.evaluations,
            w.best_evaluation
        );
    }
    let _ = writeln!(
        s,
        "The held-out columns are the ones that count: those members took no part in the search.\n\
         hf_u in N m; cost relative to the scenario's smc_ndo gains on the same members (1 + w there).\n\
         wrote {} (gains.toml, gains_w*.toml, tune.json, pareto.svg)",
        out.display()
    );
    s
}
