//! The reference run's controller inputs, from the SIL harness itself: its embedded
//! reference scenario, its plan, and `ndo_smc_sil::report::replay::record_controller_inputs`,
//! the function behind its `<out>/replay/<preset>-<controller>.bin` export (so the
//! records are the export's, without running the whole SIL job first). An exported
//! file can be read instead ([`read_sil_replay`]).

use ndo_smc::I16F16;
use ndo_smc::{ObserverGains, PiGains, SmcGains};
use ndo_smc_pil_kernel::{Header, Input, Output, Probe, ScalarKind, VelocityKind, WireScalar};
use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::plan::{Plan, PresetPlan};
use ndo_smc_sil::scenario::{LawConfig, Scenario};
use ndo_smc_sil::sim::closed_loop::LoopSetup;
use ndo_smc_sil::sim::law::{ControlLaw, ControlOutput, Observation, nominal_params};
use std::path::Path;

/// The preset the PIL runs use (the reference scenario's first, spec §2's default).
pub const PRESET: &str = "paper-figures";

/// One controller of the reference scenario, ready to replay.
pub struct Reference {
    /// The controller.
    pub controller: Controller,
    /// Its configuration, as the image will build it (probe: [`Probe::Step`]).
    pub header: Header,
    /// The loop setup (plant, noise, reference, X₀), for lockstep runs.
    pub setup: LoopSetup,
    /// A fresh host law (the SIL's `CoreLaw`), for lockstep comparisons.
    pub law: ndo_smc_sil::sim::law::LawFactory,
}

/// Parses a controller name (`pid`, `pid_fwd`, `smc`, `smc_ndo`, `smc_ndo_fixed`).
pub fn controller(name: &str) -> Result<Controller, String> {
    Controller::ALL
        .into_iter()
        .find(|c| c.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = Controller::ALL.iter().map(|c| c.name()).collect();
            format!(
                "--controller: unknown controller `{name}` ({})",
                names.join(" | ")
            )
        })
}

/// The reference scenario's setup for `controller` on [`PRESET`].
pub fn load(controller: Controller) -> Result<Reference, String> {
    load_with_encoder(controller, None)
}

/// [`load`], with `counts_per_rev` counts per wheel revolution: the plant's encoders
/// fitted and the law reading the scenario's (the recommended) speed estimator on their
/// counts, as `[plant.sensor.encoder]` makes the SIL do.
pub fn load_with_encoder(
    controller: Controller,
    counts_per_rev: Option<u32>,
) -> Result<Reference, String> {
    let mut scenario = Scenario::reference().map_err(|e| format!("reference scenario: {e}"))?;
    scenario.plant.sensor.encoder =
        counts_per_rev.map(|counts_per_rev| ndo_smc_plant::EncoderConfig {
            counts_per_rev,
            edge_error: ndo_smc_plant::DEFAULT_EDGE_ERROR,
            timer_hz: ndo_smc_plant::DEFAULT_TIMER_HZ,
        });
    let plan = Plan::new(&scenario, &[PRESET.to_owned()], &[controller])
        .map_err(|e| format!("reference scenario: {e}"))?;
    let preset = plan
        .presets
        .into_iter()
        .next()
        .ok_or("reference scenario: no preset")?;
    let header = header(&scenario, &preset, controller);
    let (_, law) = preset
        .laws
        .into_iter()
        .next()
        .ok_or("reference scenario: no law")?;
    Ok(Reference {
        controller,
        header,
        setup: preset.setup,
        law,
    })
}

/// The header that makes the image build what the SIL's `LawFactory` builds: the same
/// nominal robot, outer-loop gains, period and law gains (PI gains tuned on the host,
/// exactly as `LawFactory` tunes them, then sent as `f32`).
fn header(scenario: &Scenario, preset: &PresetPlan, controller: Controller) -> Header {
    let zero_smc = SmcGains {
        lambda: 0.0,
        switching_gain: 0.0,
        boundary_layer: 0.0,
        law: ndo_smc::SwitchingLaw::BoundaryLayer,
    };
    let zero_pi = PiGains { kp: 0.0, ki: 0.0 };
    let unused_observer = ObserverGains::paper();
    let (velocity, scalar, smc, observer, pi) = match scenario.law_config(controller) {
        LawConfig::Pi(p) => (
            VelocityKind::Pi,
            ScalarKind::F32,
            zero_smc,
            unused_observer,
            PiGains::tuned_on_mode(&preset.model, p.mode, p.bandwidth),
        ),
        LawConfig::Smc(g) => (
            VelocityKind::Smc,
            ScalarKind::F32,
            g,
            unused_observer,
            zero_pi,
        ),
        LawConfig::Ndo { gains, fixed_point } => (
            VelocityKind::SmcNdo,
            if fixed_point {
                ScalarKind::I16F16
            } else {
                ScalarKind::F32
            },
            gains.smc(),
            gains.observer,
            zero_pi,
        ),
    };
    #[allow(clippy::cast_possible_truncation)] // the controllers' period is f32, as in the SIL
    let period_s = scenario.run.period_s as f32;
    Header {
        velocity,
        scalar,
        probe: Probe::Step,
        robot: nominal_params(&preset.setup.plant.robot),
        outer: scenario.outer_loop,
        smc,
        observer,
        pi,
        period_s,
        estimator: scenario.estimator(),
    }
}

/// What the controller saw and did in every period of one closed-loop run.
pub struct Tape {
    /// Observations, k = 0, 1, ….
    pub observations: Vec<Observation>,
    /// The controller's outputs.
    pub outputs: Vec<ControlOutput>,
    /// The run's trace as CSV (the whole trajectory, shortest round-trip floats).
    pub trace_csv: Vec<u8>,
    /// The run's trace.
    pub trace: ndo_smc_sil::sim::trace::Trace,
}

/// Runs `law` in the reference closed loop, recording every period.
pub fn record(r: &Reference, law: &mut dyn ControlLaw) -> Result<Tape, String> {
    let (trace, records) = ndo_smc_sil::report::replay::record_controller_inputs(
        &r.setup,
        law,
        r.controller.has_observer(),
    )
    .map_err(|e| format!("closed loop: {e}"))?;
    let trace_csv = trace
        .to_csv_bytes()
        .map_err(|e| format!("trace CSV: {e}"))?;
    Ok(Tape {
        observations: records.iter().map(|x| x.input).collect(),
        outputs: records.iter().map(|x| x.output).collect(),
        trace_csv,
        trace,
    })
}

/// The host SIL run of `r` (its `CoreLaw`).
pub fn host_run(r: &Reference) -> Result<Tape, String> {
    record(r, r.law.instantiate().as_mut())
}

/// The records of a SIL replay export (`docs/sil.md`, "Replay files"): each period's
/// observation and the SIL's output.
pub fn read_sil_replay(path: &Path) -> Result<(Vec<Observation>, Vec<ControlOutput>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let records = ndo_smc_sil::report::replay::decode(&bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((
        records.iter().map(|x| x.input).collect(),
        records.iter().map(|x| x.output).collect(),
    ))
}

/// The replay input of one observation.
pub fn input(o: &Observation) -> Input {
    Input {
        reference: o.reference,
        pose: o.pose,
        w: o.w,
        counts: o.counts.unwrap_or_default(),
    }
}

/// An output record as the SIL loop sees it (the velocity law's values in `f32`,
/// converted exactly as the SIL's `CoreLaw` converts them); `estimated`: the law read
/// a speed estimator (the header has one), whose estimate the record carries.
pub fn control_output(o: &Output, scalar: ScalarKind, estimated: bool) -> ControlOutput {
    fn w_hat<S: WireScalar>(o: &Output) -> ndo_smc::Wheels<f32> {
        o.w_hat::<S>().map(S::to_f32)
    }
    fn as_f32<S: WireScalar>(o: &Output) -> ndo_smc::StepRecord<f32> {
        let r = o.record::<S>();
        let f = |w: ndo_smc::Wheels<S>| w.map(S::to_f32);
        ndo_smc::StepRecord {
            torque: f(r.torque),
            torque_unsat: f(r.torque_unsat),
            s: f(r.s),
            d_hat: f(r.d_hat),
            saturated: r.saturated,
        }
    }
    ControlOutput {
        wheel_ref: o.wheel_ref(),
        record: match scalar {
            ScalarKind::F32 => as_f32::<f32>(o),
            ScalarKind::I16F16 => as_f32::<I16F16>(o),
        },
        w_estimate: estimated.then(|| match scalar {
            ScalarKind::F32 => w_hat::<f32>(o),
            ScalarKind::I16F16 => w_hat::<I16F16>(o),
        }),
    }
}

/// The bits of every value in `o`, with names, for bit-for-bit comparisons (the
/// estimate: `u32::MAX` where the law read none, never an `f32`'s bits).
pub fn control_output_bits(o: &ControlOutput) -> [(&'static str, u32); 21] {
    let w = &o.wheel_ref;
    let r = &o.record;
    let w_hat = o.w_estimate.map(|w| w.map(f32::to_bits));
    let none = u32::MAX;
    [
        ("w_ref_r", w.w_ref.right.to_bits()),
        ("w_ref_l", w.w_ref.left.to_bits()),
        ("w_ref_dot_r", w.w_ref_dot.right.to_bits()),
        ("w_ref_dot_l", w.w_ref_dot.left.to_bits()),
        ("e_x", w.error.x.to_bits()),
        ("e_y", w.error.y.to_bits()),
        ("e_theta", w.error.theta.to_bits()),
        ("v_d", w.v_d.to_bits()),
        ("omega_d", w.omega_d.to_bits()),
        ("tau_r", r.torque.right.to_bits()),
        ("tau_l", r.torque.left.to_bits()),
        ("tau_unsat_r", r.torque_unsat.right.to_bits()),
        ("tau_unsat_l", r.torque_unsat.left.to_bits()),
        ("s_r", r.s.right.to_bits()),
        ("s_l", r.s.left.to_bits()),
        ("d_hat_r", r.d_hat.right.to_bits()),
        ("d_hat_l", r.d_hat.left.to_bits()),
        (
            "saturated",
            u32::from(r.saturated.right) | (u32::from(r.saturated.left) << 1),
        ),
        ("w_hat_given", u32::from(w_hat.is_some())),
        ("w_hat_r", w_hat.map_or(none, |w| w.right)),
        ("w_hat_l", w_hat.map_or(none, |w| w.left)),
    ]
}

/// The bits of every value in an observation, with names (the counters zero where the
/// observation has none; `counts_given` tells the two apart).
pub fn observation_bits(o: &Observation) -> [(&'static str, u32); 14] {
    let r = &o.reference;
    let counts = o.counts.unwrap_or_default();
    [
        ("k", u32::try_from(o.k).unwrap_or(u32::MAX)),
        ("x_r", r.pose.x.to_bits()),
        ("y_r", r.pose.y.to_bits()),
        ("theta_r", r.pose.theta.to_bits()),
        ("v_r", r.v.to_bits()),
        ("omega_r", r.omega.to_bits()),
        ("x", o.pose.x.to_bits()),
        ("y", o.pose.y.to_bits()),
        ("theta", o.pose.theta.to_bits()),
        ("w_r", o.w.right.to_bits()),
        ("w_l", o.w.left.to_bits()),
        ("counts_given", u32::from(o.counts.is_some())),
        ("n_r", counts.right),
        ("n_l", counts.left),
    ]
}
