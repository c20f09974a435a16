//! What `cargo xtask budget` measures: the replayed control steps, the pieces of the
//! control period with the link on, and the speed estimator, each with the name it has
//! in the budget and counts files.

use super::Image;
use ndo_smc_pil_kernel::Probe;
use ndo_smc_sil::controller::Controller;

/// One budget item: a name (the key in the budget and counts files), the image, the
/// controller whose reference inputs are replayed, and what the window holds.
pub struct Item {
    pub name: &'static str,
    pub image: Image,
    pub controller: Controller,
    pub probe: Probe,
    pub what: &'static str,
}

pub const ITEMS: [Item; 9] = [
    Item {
        name: "smc_ndo_f32_m4f",
        image: Image::M4,
        controller: Controller::SmcNdo,
        probe: Probe::Velocity,
        what: "two-wheel SMC-NDO step, f32, Cortex-M4F",
    },
    Item {
        name: "smc_ndo_i16f16_m4f",
        image: Image::M4,
        controller: Controller::SmcNdoFixed,
        probe: Probe::Velocity,
        what: "two-wheel SMC-NDO step, I16F16, Cortex-M4F",
    },
    Item {
        name: "smc_ndo_i16f16_m0",
        image: Image::M0,
        controller: Controller::SmcNdoFixed,
        probe: Probe::Velocity,
        what: "two-wheel SMC-NDO step, I16F16, Cortex-M0",
    },
    Item {
        name: "pi_f32_m4f",
        image: Image::M4,
        controller: Controller::Pid,
        probe: Probe::Velocity,
        what: "two-wheel PI step, f32, Cortex-M4F",
    },
    Item {
        name: "smc_f32_m4f",
        image: Image::M4,
        controller: Controller::Smc,
        probe: Probe::Velocity,
        what: "two-wheel SMC step (no observer), f32, Cortex-M4F",
    },
    Item {
        name: "outer_m4f",
        image: Image::M4,
        controller: Controller::SmcNdo,
        probe: Probe::Outer,
        what: "Kanayama outer loop, core f32 trig, Cortex-M4F",
    },
    Item {
        name: "outer_velocity_m4f",
        image: Image::M4,
        controller: Controller::SmcNdo,
        probe: Probe::Step,
        what: "outer loop (core trig) + SMC-NDO f32 step, Cortex-M4F",
    },
    Item {
        name: "outer_micromath_m4f",
        image: Image::M4Micromath,
        controller: Controller::SmcNdo,
        probe: Probe::Outer,
        what: "Kanayama outer loop, micromath trig, Cortex-M4F",
    },
    Item {
        name: "outer_velocity_micromath_m4f",
        image: Image::M4Micromath,
        controller: Controller::SmcNdo,
        probe: Probe::Step,
        what: "outer loop (micromath) + SMC-NDO f32 step, Cortex-M4F",
    },
];

/// One measured piece of the board's control period with the two-way link on
/// (`pil-host/src/period.rs`), on both images: the item name is `<stem>_m4f` / `<stem>_m0`.
pub struct LinkItem {
    pub stem: &'static str,
    pub probe: &'static str,
    pub what: &'static str,
}

impl LinkItem {
    pub fn name(&self, suffix: &str) -> String {
        format!("{}_{suffix}", self.stem)
    }
}

/// In the order of `period::Kind::ALL`.
pub const LINK_ITEMS: [LinkItem; 6] = [
    LinkItem {
        stem: "link_period_streaming",
        probe: "link_period",
        what: "control period: one Reference handled, tick, telemetry (500 Hz)",
    },
    LinkItem {
        stem: "link_build_params",
        probe: "link_build",
        what: "idle task: Built::new of a SetParams candidate, worst group (AppConfig::new)",
    },
    LinkItem {
        stem: "link_period_full_queue",
        probe: "link_period",
        what: "control period: 7 SetParams queued, 1 swapped in, 1 handed out, tick, telemetry",
    },
    LinkItem {
        stem: "telemetry_encode",
        probe: "link_encode",
        what: "encode_board of the largest telemetry frame (idle task)",
    },
    LinkItem {
        stem: "link_period_mixed",
        probe: "link_period",
        what: "control period: 1 SetParams swapped in + 5 Identify/GetParams, tick, telemetry",
    },
    LinkItem {
        stem: "link_period_swap",
        probe: "link_period",
        what: "control period: a built SetParams swapped in and answered, tick, telemetry",
    },
];

/// One measured speed-estimator run (`pil-host/src/estimator.rs`): the item name, the
/// image it runs on and its index in the kernel's `estimator::RUNS`.
pub struct EstimatorItem {
    pub name: &'static str,
    pub image: Image,
    pub run: usize,
    pub what: &'static str,
}

/// The board's estimator per call (both wheels): the M4F in f32, the M0 in Q16.16.
pub const ESTIMATOR_ITEMS: [EstimatorItem; 4] = [
    EstimatorItem {
        name: "estimator_observer_f32_m4f",
        image: Image::M4,
        run: 0,
        what: "speed estimator step, observer (default), f32, Cortex-M4F",
    },
    EstimatorItem {
        name: "estimator_pll_f32_m4f",
        image: Image::M4,
        run: 1,
        what: "speed estimator step, PLL, f32, Cortex-M4F",
    },
    EstimatorItem {
        name: "estimator_observer_i16f16_m0",
        image: Image::M0,
        run: 2,
        what: "speed estimator step, observer (default), I16F16, Cortex-M0",
    },
    EstimatorItem {
        name: "estimator_pll_i16f16_m0",
        image: Image::M0,
        run: 3,
        what: "speed estimator step, PLL, I16F16, Cortex-M0",
    },
];
