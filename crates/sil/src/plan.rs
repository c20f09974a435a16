//! A scenario turned into runnable jobs: per preset a loop setup and one controller
//! factory per selected controller, each built once by the core's own builders, whose
//! errors are mapped back to the scenario's field paths and lines.

use crate::controller::Controller;
use crate::scenario::{InitialState, LawConfig, Scenario, ScenarioError};
use crate::sim::closed_loop::{LoopError, LoopSetup, simulate};
use crate::sim::law::{LawFactory, nominal_params};
use crate::sim::path::Trajectory;
use crate::sim::trace::Trace;
use ndo_smc::{ConfigError, Field, NominalModel};
use ndo_smc_plant::{NoiseTable, RobotState, SpeedNoiseConfig};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// One preset of a plan.
#[derive(Debug, Clone)]
pub struct PresetPlan {
    /// Preset name.
    pub name: String,
    /// Plant, noise, period, reference and X₀.
    pub setup: LoopSetup,
    /// The controllers' nominal model (the plant's nominal parameters).
    pub model: NominalModel,
    /// The selected controllers, validated.
    pub laws: Vec<(Controller, LawFactory)>,
}

/// The traces of every controller run on one robot preset.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PresetRun {
    /// Preset name; also the sub-directory of its outputs.
    pub preset: String,
    /// One trace per controller.
    pub traces: BTreeMap<Controller, Trace>,
}

/// Everything a harness run simulates.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The scenario the plan was made from.
    pub scenario: Scenario,
    /// The selected presets, in scenario order.
    pub presets: Vec<PresetPlan>,
    /// What the user should know before the results (e.g. a start far from the path).
    pub warnings: Vec<String>,
}

/// A start this far from the path's first pose is worth a warning \[m\].
const FAR_START_M: f64 = 0.1;
/// Likewise for the heading \[rad\].
const FAR_START_RAD: f64 = 0.5;

/// X₀: the scenario's `[initial]`, else the path's first pose at rest; with a warning
/// when the given start is far from the path.
fn initial_state(scenario: &Scenario, path: &Trajectory) -> (RobotState, Vec<String>) {
    let start = path.at(0.0);
    let Some(x0) = &scenario.initial else {
        return (InitialState::at_rest_on(&start).robot_state(), Vec::new());
    };
    let mut warnings = Vec::new();
    let off = libm::hypot(x0.x - start.x, x0.y - start.y);
    let turn = (x0.theta - start.theta).rem_euclid(std::f64::consts::TAU);
    let turn = turn.min(std::f64::consts::TAU - turn);
    if off > FAR_START_M || turn > FAR_START_RAD {
        warnings.push(format!(
            "initial: the robot starts {off:.3} m and {turn:.2} rad from the path's start \
             ({:.3}, {:.3}, {:.3}); leave [initial] out to start on the path at rest",
            start.x, start.y, start.theta
        ));
    }
    (x0.robot_state(), warnings)
}

/// A warning when one count per period is coarser than the wheel speeds the path needs:
/// the count difference then reads 0 or one count, and even an estimator has to bridge
/// several periods without an edge. `robot` gives the wheel radius and track width.
fn coarse_encoder(
    scenario: &Scenario,
    path: &Trajectory,
    robot: &ndo_smc_plant::RobotConfig,
    preset: &str,
) -> Option<String> {
    let encoder = scenario.plant.sensor.encoder.as_ref()?;
    let count_speed =
        std::f64::consts::TAU / (f64::from(encoder.counts_per_rev) * scenario.run.period_s);
    // The path's mean wheel speed |v ± ω·b/2|/r over the run, sampled every 10 ms.
    let n = ((scenario.run.duration_s / 0.01) as usize).max(1);
    let mean = (0..n)
        .map(|i| {
            let r = path.at(i as f64 * 0.01);
            let half = r.omega * robot.track_width / 2.0;
            ((r.v + half).abs() + (r.v - half).abs()) / (2.0 * robot.wheel_radius)
        })
        .sum::<f64>()
        / n as f64;
    (count_speed > mean).then(|| {
        format!(
            "plant.sensor.encoder: one count per period is {count_speed:.3} rad/s of wheel \
             speed, above the path's mean wheel speed of {mean:.3} rad/s on `{preset}`: the \
             count changes less than once a period; expect the speed estimate (and the \
             torque) to be as coarse (counts_per_rev = {} per wheel revolution: with the \
             encoder on the motor shaft, times the gear ratio)",
            encoder.counts_per_rev
        )
    })
}

fn selection_error(path: &str, message: String) -> ScenarioError {
    ScenarioError::new(path, message)
}

/// Where a core builder's field lives in the scenario, for controller `section`.
fn core_field_path(field: Field, section: &str, preset: &str) -> String {
    let robot = |f: &str| format!("robots.{preset}.{f}");
    match field {
        Field::Mass => robot("mass"),
        Field::YawInertia => robot("yaw_inertia"),
        Field::WheelRadius => robot("wheel_radius"),
        Field::TrackWidth => robot("track_width"),
        Field::WheelInertia => robot("wheel_inertia"),
        Field::ViscousFriction => robot("viscous_friction"),
        Field::TorqueMinRight
        | Field::TorqueMinLeft
        | Field::TorqueMaxRight
        | Field::TorqueMaxLeft => robot("torque_limit"),
        Field::Inertia | Field::InertiaInverse | Field::WheelMap => format!("robots.{preset}"),
        Field::Period => "run.period_s".into(),
        Field::Kp | Field::Ki => format!("{section}.bandwidth"),
        Field::Kx => "outer_loop.kx".into(),
        Field::Ky => "outer_loop.ky".into(),
        Field::Ktheta => "outer_loop.ktheta".into(),
        Field::EstimatorBandwidth => "speed_estimator.bandwidth".into(),
        Field::CountsPerRev => "plant.sensor.encoder.counts_per_rev".into(),
        Field::TimerHz => "plant.sensor.encoder.timer_hz".into(),
        // The law's gains (λ, K, Φ, observer.gain, and any gain added to the core):
        // the core names them as the controller's table does.
        _ => {
            format!("{section}.{}", field.name())
        }
    }
}

/// A core builder's error as a scenario error at the field's path, for controller
/// `section` (empty: the nominal model) on robot preset `preset`.
pub fn core_error(e: ConfigError, section: &str, preset: &str) -> ScenarioError {
    let full = e.detailed().to_string();
    let prefix = format!("{}: ", e.field().name());
    let message = full.strip_prefix(&prefix).unwrap_or(&full).to_string();
    let detail = if matches!(
        e.field(),
        Field::Inertia | Field::InertiaInverse | Field::WheelMap
    ) {
        format!("{message} ({})", e.field().name())
    } else {
        message
    };
    ScenarioError::new(
        core_field_path(e.field(), section, preset),
        format!("{detail} (robot preset `{preset}`)"),
    )
}

impl Plan {
    /// The plan for the presets and controllers selected (empty selection: all of the
    /// scenario's). One terrain-noise table is made and shared by every run.
    ///
    /// # Errors
    /// A selected preset or controller that the scenario does not list (path `presets`
    /// or `controllers`), or a configuration the core's builders reject, named by its
    /// scenario path and line (`smc.lambda (line 31): must not be negative …`).
    pub fn new(
        scenario: &Scenario,
        presets: &[String],
        controllers: &[Controller],
    ) -> Result<Self, ScenarioError> {
        for p in presets {
            if !scenario.presets.contains(p) {
                return Err(selection_error(
                    "presets",
                    format!(
                        "--preset {p}: the scenario runs {}",
                        scenario.presets.join(", ")
                    ),
                ));
            }
        }
        for c in controllers {
            if !scenario.controllers.contains(c) {
                return Err(selection_error(
                    "controllers",
                    format!("--controller {c}: the scenario does not run it"),
                ));
            }
        }
        let chosen_presets: Vec<&String> = scenario
            .presets
            .iter()
            .filter(|p| presets.is_empty() || presets.contains(p))
            .collect();
        let chosen_controllers: Vec<Controller> = scenario
            .controllers
            .iter()
            .copied()
            .filter(|c| controllers.is_empty() || controllers.contains(c))
            .collect();
        let steps = scenario.run.steps();
        let reference = Trajectory::new(&scenario.reference, scenario.base_dir())
            .map_err(|e| scenario.locate(e))?;
        let (initial, mut warnings) = initial_state(scenario, &reference);
        let noise = NoiseTable::new(scenario.plant.seed, scenario.run.period_s, steps);
        let mut out = Vec::new();
        for name in chosen_presets {
            let plant = scenario
                .plant_config(name)
                .ok_or_else(|| selection_error("presets", format!("unknown preset `{name}`")))?;
            let model = NominalModel::new(&nominal_params(&plant.robot))
                .map_err(|e| scenario.locate(core_error(e, "", name)))?;
            warnings.extend(coarse_encoder(scenario, &reference, &plant.robot, name));
            let mut laws = Vec::new();
            for &c in &chosen_controllers {
                let f = Self::factory(scenario, &model, &scenario.law_config(c))
                    .map_err(|e| scenario.locate(core_error(e, c.name(), name)))?;
                laws.push((c, f));
            }
            out.push(PresetPlan {
                name: name.clone(),
                setup: LoopSetup {
                    plant,
                    noise: noise.clone(),
                    period_s: scenario.run.period_s,
                    steps,
                    reference: reference.clone(),
                    initial,
                    speed_noise: None,
                },
                model,
                laws,
            });
        }
        Ok(Self {
            scenario: scenario.clone(),
            presets: out,
            warnings,
        })
    }

    /// A validated controller from `law` for `model` with the scenario's outer loop and period.
    pub fn factory(
        scenario: &Scenario,
        model: &NominalModel,
        law: &LawConfig,
    ) -> Result<LawFactory, ndo_smc::ConfigError> {
        #[allow(clippy::cast_possible_truncation)] // the controllers' period is f32
        let period = scenario.run.period_s as f32;
        LawFactory::new(
            law,
            model,
            &scenario.outer_loop,
            scenario.estimator().as_ref(),
            period,
        )
    }

    /// The same plan with white wheel-speed noise of σ `std_dev` \[rad/s\] from `seed`.
    pub fn with_speed_noise(&self, std_dev: f64, seed: u64) -> Self {
        let mut p = self.clone();
        for preset in &mut p.presets {
            preset.setup.plant.sensor.speed_noise = Some(SpeedNoiseConfig { std_dev, seed });
        }
        p
    }

    /// Every (preset index, controller) job, in report order.
    pub fn jobs(&self) -> Vec<(usize, usize)> {
        self.presets
            .iter()
            .enumerate()
            .flat_map(|(i, p)| (0..p.laws.len()).map(move |j| (i, j)))
            .collect()
    }

    /// Runs job (preset index, controller index).
    pub fn run_job(&self, (i, j): (usize, usize)) -> Result<Trace, LoopError> {
        let p = &self.presets[i];
        let (c, f) = &p.laws[j];
        simulate(&p.setup, f.instantiate().as_mut(), c.has_observer())
    }

    fn collect(
        &self,
        traces: Vec<((usize, usize), Result<Trace, LoopError>)>,
    ) -> Result<Vec<PresetRun>, LoopError> {
        let mut runs: Vec<PresetRun> = self
            .presets
            .iter()
            .map(|p| PresetRun {
                preset: p.name.clone(),
                traces: BTreeMap::new(),
            })
            .collect();
        for ((i, j), t) in traces {
            runs[i].traces.insert(self.presets[i].laws[j].0, t?);
        }
        Ok(runs)
    }

    /// Runs every job on the rayon pool.
    pub fn run_parallel(&self) -> Result<Vec<PresetRun>, LoopError> {
        self.run_parallel_with(&|| {})
    }

    /// [`Self::run_parallel`], calling `done` as each job finishes (for a progress bar);
    /// the traces do not depend on the order in which the jobs finish.
    pub fn run_parallel_with(&self, done: &(dyn Fn() + Sync)) -> Result<Vec<PresetRun>, LoopError> {
        let traces = self
            .jobs()
            .into_par_iter()
            .map(|job| {
                let t = self.run_job(job);
                done();
                (job, t)
            })
            .collect();
        self.collect(traces)
    }

    /// Runs every job one after the other on this thread.
    pub fn run_sequential(&self) -> Result<Vec<PresetRun>, LoopError> {
        let traces = self
            .jobs()
            .into_iter()
            .map(|job| (job, self.run_job(job)))
            .collect();
        self.collect(traces)
    }
}
