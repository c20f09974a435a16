//! The tuning ensemble: members drawn from `[tune]` (terrain seed, plant mass and
//! inertia, wheel-speed noise, path), each with an index, and the evaluation of one
//! member with one set of gains as a pure function of the two.
//!
//! Member i's draw depends only on the seed and on i (draws are taken in index order
//! from one SplitMix64 stream, as the robustness sweep's): members 0..n_tuning are the
//! tuning set, the next n_held_out the held-out set, so any index range can be
//! evaluated on its own (e.g. one shard of a larger run).

pub mod memo;

use crate::batch::{self, Items};
use crate::controller::Controller;
use crate::plan::{Plan, PresetPlan, core_error};
use crate::scenario::{LawConfig, Scenario, ScenarioError, TuneSection};
use crate::sim::closed_loop::{LoopSetup, simulate_reusing};
use crate::sim::law::LawFactory;
use crate::sim::path::Trajectory;
use crate::sim::trace::Trace;
use crate::verdict::error::VerdictError;
use crate::verdict::metrics::{Metrics, MetricsConfig};
use ndo_smc::{EstimatorParams, NominalModel};
use ndo_smc_plant::{NoiseTable, SpeedNoiseConfig, SpeedNoiseTable, SplitMix64};
use serde::{Deserialize, Serialize};
use std::cell::Cell;
use std::ops::Range;
use std::sync::OnceLock;

/// What varies between members.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Draw {
    /// The member's index (0-based; tuning members first).
    pub index: usize,
    /// Terrain-noise seed.
    pub terrain_seed: u64,
    /// Seed of the wheel-speed noise stream.
    pub sensor_seed: u64,
    /// Plant mass / nominal mass.
    pub mass_factor: f64,
    /// Plant yaw inertia / nominal.
    pub inertia_factor: f64,
    /// White wheel-speed noise σ \[rad/s\].
    pub noise_std_dev: f64,
    /// Index into the ensemble's paths (member i: i mod the number of paths).
    pub path: usize,
}

/// Generator outputs each draw takes: two seeds, then three uniforms.
const OUTPUTS_PER_DRAW: u64 = 5;

/// Draw `index` of `section`: the five outputs after the first 5·`index` of the seed's
/// stream (the generator seeks there, so member i is built without drawing 0..i).
pub fn draw(section: &TuneSection, index: usize) -> Draw {
    let mut rng = SplitMix64::new(section.seed);
    rng.advance((index as u64).wrapping_mul(OUTPUTS_PER_DRAW));
    let within = |[lo, hi]: [f64; 2], u: f64| lo + (hi - lo) * u;
    let terrain_seed = rng.next_u64();
    let sensor_seed = rng.next_u64();
    let mass_factor = within(section.mass_factor, rng.uniform());
    let inertia_factor = within(section.inertia_factor, rng.uniform());
    let noise_std_dev = within(section.noise_std_dev, rng.uniform());
    Draw {
        index,
        terrain_seed,
        sensor_seed,
        mass_factor,
        inertia_factor,
        noise_std_dev,
        path: index % section.paths.len().max(1),
    }
}

/// The first `n` draws of `section`.
pub fn draws(section: &TuneSection, n: usize) -> Vec<Draw> {
    (0..n).map(|i| draw(section, i)).collect()
}

/// One member: its draw and the closed-loop setup made from it.
#[derive(Debug, Clone)]
pub struct Member {
    /// What was drawn.
    pub draw: Draw,
    /// Plant, noise, period, reference and X₀ of its run.
    pub setup: LoopSetup,
    /// The controllers' nominal model (the preset's nominal parameters, not the drawn plant).
    pub model: NominalModel,
}

/// The result of one member's run with one set of gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// The run's metrics (spec §5, `t_conv` against Φ = 0.1 rad/s for every controller).
    Ran(Metrics),
    /// A core builder rejected the gains: the candidate is infeasible.
    Rejected,
}

thread_local! {
    /// Each thread's last evaluation trace, whose memory the next evaluation records
    /// into: the metrics' columns of a 40 s run are ~5.5 MB (all of them ~9 MB), and fresh
    /// pages cost a fifth of a run. An evaluation is scored, never written, so only those
    /// columns are recorded.
    static TRACE: Cell<Trace> = Cell::new(Trace::metrics_only());
}

/// Tuning members whose noise tables an [`Ensemble`] keeps (terrain and wheel-speed
/// noise, 1.28 MB for a 40 s run at 1 kHz: at most 164 MB); the held-out members, each
/// run once, keep none.
pub const CACHED_TABLES: usize = 128;

/// A member's noise, computed once: the terrain's, and the wheel-speed sensor's if any.
#[derive(Debug, Clone)]
struct MemberTables {
    terrain: NoiseTable,
    speed: Option<SpeedNoiseTable>,
}

/// A `[tune]` ensemble: what every member shares, each member built from its draw when
/// it is run and dropped once scored, so memory does not grow with the number of members.
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// The scenario (outer loop, period) every controller is built with.
    scenario: Scenario,
    /// The robot preset of every member.
    pub preset: String,
    /// The draws' seed and ranges.
    section: TuneSection,
    /// Per path, the setup a member starts from and the controllers' nominal model.
    paths: Vec<PresetPlan>,
    /// Tuning members, then held-out members.
    len: usize,
    /// The noise tables of the first [`CACHED_TABLES`] tuning members, made at their
    /// first run: a search runs each of them once per candidate, and the terrain table is
    /// the one part of a member that costs time to build (~12 % of a 40 s evaluation);
    /// the speed-noise table saves drawing that noise in every run.
    tables: Vec<OnceLock<MemberTables>>,
    /// Number of tuning members (the first ones).
    pub tuning: usize,
    /// The metrics' windows; Φ = 0.1 rad/s for `t_conv` whatever the candidate's Φ.
    pub metrics: MetricsConfig,
}

impl Ensemble {
    /// The ensemble `section` describes on `scenario` (its robot preset, outer loop and
    /// period, its `[reference]` unless `section.paths` lists paths).
    ///
    /// # Errors
    /// A path or robot that cannot be built, named by its scenario path.
    pub fn new(scenario: &Scenario, section: &TuneSection) -> Result<Self, ScenarioError> {
        let preset = match &section.preset {
            Some(p) => p.clone(),
            None => scenario.presets.first().cloned().unwrap_or_default(),
        };
        let mut base = scenario.clone();
        base.presets = vec![preset.clone()];
        base.controllers = vec![Controller::SmcNdo];
        base.run.duration_s = section.duration(scenario.run.duration_s);
        let own_path = vec![scenario.reference.clone()];
        let paths = if section.paths.is_empty() {
            &own_path
        } else {
            &section.paths
        };
        let mut plans = Vec::new();
        for (i, path) in paths.iter().enumerate() {
            let mut s = base.clone();
            if !section.paths.is_empty() {
                s.reference = path.clone();
                s.initial = None;
            }
            let plan = Plan::new(&s, &[], &[]).map_err(|mut e| {
                if !section.paths.is_empty() {
                    e.path = format!("tune.paths[{i}]: {}", e.path);
                }
                e
            })?;
            let Some(mut p) = plan.presets.into_iter().next() else {
                return Err(ScenarioError::new("tune.preset", "no preset to tune on"));
            };
            // Every member on this path reads the same reference points: computed once.
            let setup = &mut p.setup;
            setup.reference = setup.reference.sampled(setup.period_s, setup.steps);
            plans.push(p);
        }
        let tuning = section.tuning_members;
        Ok(Self {
            scenario: base,
            preset,
            section: section.clone(),
            paths: plans,
            len: tuning + section.held_out_members,
            tables: (0..tuning.min(CACHED_TABLES))
                .map(|_| OnceLock::new())
                .collect(),
            tuning,
            metrics: MetricsConfig::default(),
        })
    }

    /// Members in the ensemble, tuning and held out.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` for an ensemble of no members.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Draw `index`, `None` outside the ensemble.
    pub fn draw(&self, index: usize) -> Option<Draw> {
        (index < self.len).then(|| draw(&self.section, index))
    }

    /// The reference path of each of the ensemble's paths, in order (member i runs path
    /// i mod their number).
    pub fn references(&self) -> impl Iterator<Item = &Trajectory> {
        self.paths.iter().map(|p| &p.setup.reference)
    }

    /// Member `index`, built from its draw (`None` outside the ensemble).
    pub fn member(&self, index: usize) -> Option<Member> {
        let d = self.draw(index)?;
        let p = self.paths.get(d.path)?;
        let mut setup = p.setup.clone();
        setup.plant.seed = d.terrain_seed;
        setup.plant.robot.mass_factor = d.mass_factor;
        setup.plant.robot.inertia_factor = d.inertia_factor;
        let speed_noise = (d.noise_std_dev > 0.0).then_some(SpeedNoiseConfig {
            std_dev: d.noise_std_dev,
            seed: d.sensor_seed,
        });
        let tables = || MemberTables {
            terrain: NoiseTable::new(d.terrain_seed, setup.period_s, setup.steps),
            speed: speed_noise
                .as_ref()
                .map(|n| SpeedNoiseTable::new(n, setup.steps)),
        };
        let MemberTables { terrain, speed } = match self.tables.get(index) {
            Some(cached) => cached.get_or_init(tables).clone(),
            None => tables(),
        };
        setup.noise = terrain;
        setup.speed_noise = speed;
        setup.plant.sensor.speed_noise = speed_noise;
        Some(Member {
            draw: d,
            setup,
            model: p.model,
        })
    }

    /// Indices of the tuning set.
    pub fn tuning_set(&self) -> Range<usize> {
        0..self.tuning
    }

    /// Indices of the held-out set.
    pub fn held_out_set(&self) -> Range<usize> {
        self.tuning..self.len
    }

    /// The scenario's own gains of `controller` (the "paper" gains in `scenarios/paper.toml`).
    pub fn scenario_law(&self, controller: Controller) -> LawConfig {
        self.scenario.law_config(controller)
    }

    /// The speed estimator the scenario fits (`None`: no encoder, the controllers read
    /// the sensor's speed).
    pub fn estimator(&self) -> Option<EstimatorParams> {
        self.scenario.estimator()
    }

    /// Member `index` run with `controller`'s law `law`: a pure function of the two (the
    /// same arguments give the same bits on any thread or machine).
    ///
    /// # Errors
    /// An index outside the ensemble, or a run that cannot start (a plant the scenario's
    /// checks should have refused).
    pub fn evaluate(
        &self,
        index: usize,
        controller: Controller,
        law: &LawConfig,
    ) -> Result<Outcome, VerdictError> {
        self.evaluate_with(index, controller, law, self.estimator().as_ref())
    }

    /// [`Self::evaluate`] with the controller reading `estimator` (what the scenario fits
    /// but e.g. with a tuned bandwidth) instead of the scenario's estimator.
    ///
    /// # Errors
    /// As [`Self::evaluate`].
    pub fn evaluate_with(
        &self,
        index: usize,
        controller: Controller,
        law: &LawConfig,
        estimator: Option<&EstimatorParams>,
    ) -> Result<Outcome, VerdictError> {
        let Some(m) = self.member(index) else {
            return Err(VerdictError::Scenario(ScenarioError::new(
                "tune",
                format!("member {index} is not in the ensemble of {}", self.len),
            )));
        };
        #[allow(clippy::cast_possible_truncation)] // the controllers' period is f32
        let period = self.scenario.run.period_s as f32;
        let built = LawFactory::new(law, &m.model, &self.scenario.outer_loop, estimator, period);
        let Ok(factory) = built else {
            return Ok(Outcome::Rejected);
        };
        let trace = simulate_reusing(
            &m.setup,
            factory.instantiate().as_mut(),
            controller.has_observer(),
            TRACE.take(),
        )?;
        let metrics = Metrics::compute(&trace, &self.metrics);
        TRACE.set(trace);
        metrics
            .map(Outcome::Ran)
            .map_err(|source| VerdictError::Metrics {
                preset: self.preset.clone(),
                controller,
                source,
            })
    }

    /// Why the core rejects `law`, or `None` when it builds (for messages).
    pub fn rejection(&self, controller: Controller, law: &LawConfig) -> Option<ScenarioError> {
        let m = self.paths.first()?;
        Plan::factory(&self.scenario, &m.model, law)
            .err()
            .map(|e| core_error(e, controller.name(), &self.preset))
    }

    /// [`Self::evaluate`] on every index of `set`, in parallel, results in index order.
    ///
    /// # Errors
    /// As [`Self::evaluate`].
    pub fn evaluate_set(
        &self,
        set: Range<usize>,
        controller: Controller,
        law: &LawConfig,
    ) -> Result<Vec<Outcome>, VerdictError> {
        self.evaluate_set_with(set, controller, law, self.estimator().as_ref())
    }

    /// [`Self::evaluate_with`] on every index of `set`, in parallel, results in index order.
    ///
    /// # Errors
    /// As [`Self::evaluate`].
    pub fn evaluate_set_with(
        &self,
        set: Range<usize>,
        controller: Controller,
        law: &LawConfig,
        estimator: Option<&EstimatorParams>,
    ) -> Result<Vec<Outcome>, VerdictError> {
        let scoring = Scoring {
            ensemble: self,
            first: set.start,
            len: set.len(),
            controller,
            law,
            estimator,
        };
        batch::scored(&scoring, 0..scoring.len, None)
    }
}

/// Members `first..first + len` with one set of gains, as the batch's lazy sequence:
/// member i is built when the pool schedules it and dropped once scored.
struct Scoring<'a> {
    ensemble: &'a Ensemble,
    first: usize,
    len: usize,
    controller: Controller,
    law: &'a LawConfig,
    estimator: Option<&'a EstimatorParams>,
}

impl Items for Scoring<'_> {
    type Output = Outcome;

    fn total(&self) -> usize {
        self.len
    }

    fn item(&self, k: usize) -> Result<Outcome, VerdictError> {
        let e = self.ensemble;
        e.evaluate_with(self.first + k, self.controller, self.law, self.estimator)
    }
}
