//! The cycle budget: per-call instruction counts (min, mean, max) of the control
//! code on the emulated cores over the reference-run inputs, written to a counts
//! file and checked against the committed budget file.

use crate::board::Board;
use crate::calibrate;
use crate::replay::{self, Source};
pub use crate::stats::Stats;
use ndo_smc_pil_kernel::Probe;
use ndo_smc_sil::controller::Controller;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Which image a measurement runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Image {
    /// Cortex-M4F (mps2-an386), outer loop with the core's own f32 trig.
    M4,
    /// Cortex-M4F, outer loop with micromath trig (the core's `micromath` feature).
    M4Micromath,
    /// Cortex-M0 (microbit).
    M0,
}

/// Paths of the three images.
pub struct Images {
    /// [`Image::M4`].
    pub m4: PathBuf,
    /// [`Image::M4Micromath`].
    pub m4_micromath: PathBuf,
    /// [`Image::M0`].
    pub m0: PathBuf,
}

impl Images {
    fn get(&self, i: Image) -> (Board, &Path) {
        match i {
            Image::M4 => (Board::Mps2An386, &self.m4),
            Image::M4Micromath => (Board::Mps2An386, &self.m4_micromath),
            Image::M0 => (Board::Microbit, &self.m0),
        }
    }
}

/// One budget item: a name (the key in the budget and counts files), the image, the
/// controller whose reference inputs are replayed, and what the window holds.
struct Item {
    name: &'static str,
    image: Image,
    controller: Controller,
    probe: Probe,
    what: &'static str,
}

const ITEMS: [Item; 9] = [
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
struct LinkItem {
    stem: &'static str,
    probe: &'static str,
    what: &'static str,
}

impl LinkItem {
    fn name(&self, suffix: &str) -> String {
        format!("{}_{suffix}", self.stem)
    }
}

/// In the order of `period::Kind::ALL`.
const LINK_ITEMS: [LinkItem; 6] = [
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
struct EstimatorItem {
    name: &'static str,
    image: Image,
    run: usize,
    what: &'static str,
}

/// The board's estimator per call (both wheels): the M4F in f32, the M0 in Q16.16.
const ESTIMATOR_ITEMS: [EstimatorItem; 4] = [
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

/// One item's budget.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ItemBudget {
    /// Most instructions one call may take (enforced).
    pub max: u64,
    /// The item's goal, if it has one (reported, met or not).
    pub goal: Option<u64>,
}

/// The committed budget file (`crates/firmware/budget.toml`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetFile {
    /// Budget per item name.
    pub items: BTreeMap<String, ItemBudget>,
    /// Largest acceptable |w_ref(micromath) − w_ref(core trig)| over the replay \[rad/s\]
    /// (the key keeps its name from when the default trig was libm's).
    pub micromath_w_ref_max_abs_err_rad_s: f64,
    /// The flood check's limits per board (`[flood.<board>]`).
    #[serde(default)]
    pub flood: BTreeMap<String, crate::flood::FloodBudget>,
    /// Stack limits per board (`[stack.<board>]`).
    #[serde(default)]
    pub stack: BTreeMap<String, crate::stack::StackBudget>,
}

/// One measured item in the counts file.
#[derive(Debug, Serialize)]
struct Measured {
    what: &'static str,
    board: &'static str,
    controller: &'static str,
    probe: &'static str,
    #[serde(flatten)]
    stats: Stats,
    budget_max: u64,
    goal: Option<u64>,
    goal_met: Option<bool>,
}

/// The accuracy of the micromath outer loop against the default (core trig) one, over
/// the replay (`micromath_vs_libm` in the counts file, named when the default was libm).
#[derive(Debug, Serialize)]
struct Accuracy {
    w_ref_max_abs_err_rad_s: f64,
    w_ref_dot_max_abs_err_rad_s2: f64,
    replay_steps: usize,
}

/// The counts file (format in `docs/firmware.md`).
#[derive(Debug, Serialize)]
struct Counts {
    format: u32,
    unit: &'static str,
    command: &'static str,
    items: BTreeMap<String, Measured>,
    micromath_vs_libm: Accuracy,
}

/// The verdict on one item: a short text, the goal's status, and the failure (over
/// budget, or no budget at all) if any.
fn judge(stats: &Stats, limit: Option<ItemBudget>) -> (String, String, Option<String>) {
    let goal_note = match limit.and_then(|l| l.goal) {
        Some(g) if stats.max <= g => format!("goal {g} met"),
        Some(g) => format!("goal {g} NOT MET"),
        None => String::new(),
    };
    match limit {
        Some(l) if stats.max <= l.max => (format!("ok (budget {})", l.max), goal_note, None),
        Some(l) => (
            format!("OVER BUDGET {}", l.max),
            goal_note,
            Some(format!("max {} > budget {}", stats.max, l.max)),
        ),
        None => ("NO BUDGET".into(), goal_note, Some("no budget".into())),
    }
}

/// Reads and parses the budget file.
pub fn read_budget(path: &Path) -> Result<BudgetFile, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("budget file {}: {e}", path.display()))?;
    toml::from_str(&text).map_err(|e| format!("budget file {}: {e}", path.display()))
}

/// Max |a − b| of one wheel pair over two output sequences.
fn max_abs_err(
    a: &[ndo_smc_pil_kernel::Output],
    b: &[ndo_smc_pil_kernel::Output],
    pick: impl Fn(&ndo_smc::WheelReference) -> ndo_smc::Wheels<f32>,
) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let (p, q) = (pick(&x.wheel_ref()), pick(&y.wheel_ref()));
            let d = |u: f32, v: f32| (f64::from(u) - f64::from(v)).abs();
            d(p.right, q.right).max(d(p.left, q.left))
        })
        .fold(0.0, f64::max)
}

/// `budget`: measures every item, writes `out` (JSON), and fails if a count exceeds
/// its budget or an item has none.
pub fn run(
    images: &Images,
    plugin: &Path,
    budget_path: &Path,
    out: &Path,
    work: &Path,
) -> Result<(), String> {
    let budget = read_budget(budget_path)?;
    println!(
        "{:<30} {:>6} {:>9} {:>6}  (instructions per call)",
        "item", "min", "mean", "max"
    );
    let mut overheads = BTreeMap::new();
    let mut items = BTreeMap::new();
    let mut failures = Vec::new();
    let mut accuracy = None;
    for item in &ITEMS {
        let (board, image) = images.get(item.image);
        let overhead = match overheads.get(image) {
            Some(o) => *o,
            None => {
                let o = calibrate::overhead(board, image, plugin, work)?;
                overheads.insert(image.to_owned(), o);
                o
            }
        };
        let p = replay::prepare(item.controller, Source::Reference, item.probe)?;
        let run = replay::run_image(
            board,
            image,
            &p.header,
            &p.inputs,
            work,
            item.name,
            Some(plugin),
        )?;
        if item.image == Image::M4Micromath {
            // A different outer loop from the host's (core trig) build: compare values.
            let w_ref = max_abs_err(&run.outputs, &p.host, |r| r.w_ref);
            let w_ref_dot = max_abs_err(&run.outputs, &p.host, |r| r.w_ref_dot);
            accuracy = Some(Accuracy {
                w_ref_max_abs_err_rad_s: w_ref,
                w_ref_dot_max_abs_err_rad_s2: w_ref_dot,
                replay_steps: p.inputs.len(),
            });
        } else {
            replay::compare(&p.host, &run.outputs, &p.inputs, p.header.scalar)
                .map_err(|e| format!("{}: {e}", item.name))?;
        }
        let stats = Stats::of(
            run.counts.as_deref().unwrap_or_default(),
            overhead,
            p.inputs.len(),
        )?;
        let limit = budget.items.get(item.name).copied();
        let goal = limit.and_then(|l| l.goal);
        let goal_met = goal.map(|g| stats.max <= g);
        let (verdict, goal_note, failure) = judge(&stats, limit);
        if let Some(f) = failure {
            failures.push(format!("{}: {f} ({})", item.name, budget_path.display()));
        }
        println!(
            "{:<30} {:>6} {:>9.1} {:>6}  {verdict:<18} {goal_note:<18} {}",
            item.name, stats.min, stats.mean, stats.max, item.what
        );
        items.insert(
            item.name.to_owned(),
            Measured {
                what: item.what,
                board: board.machine(),
                controller: item.controller.name(),
                probe: match item.probe {
                    Probe::Step => "outer+velocity",
                    Probe::Velocity => "velocity",
                    Probe::Outer => "outer",
                },
                stats,
                budget_max: limit.map(|l| l.max).unwrap_or_default(),
                goal,
                goal_met,
            },
        );
    }
    for (image, suffix) in [(Image::M4, "m4f"), (Image::M0, "m0")] {
        let (board, path) = images.get(image);
        let overhead = match overheads.get(path) {
            Some(o) => *o,
            None => calibrate::overhead(board, path, plugin, work)?,
        };
        let stats = crate::period::measure(board, path, plugin, overhead, work)?;
        for ((item, stats), kind) in LINK_ITEMS.iter().zip(stats).zip(crate::period::Kind::ALL) {
            let name = item.name(suffix);
            let limit = budget.items.get(&name).copied();
            let goal = limit.and_then(|l| l.goal);
            let (verdict, goal_note, failure) = judge(&stats, limit);
            if let Some(f) = failure {
                failures.push(format!("{name}: {f} ({})", budget_path.display()));
            }
            println!(
                "{name:<30} {:>6} {:>9.1} {:>6}  {verdict:<18} {goal_note:<18} {}",
                stats.min, stats.mean, stats.max, item.what
            );
            if image == Image::M4 {
                #[allow(clippy::cast_precision_loss)] // counts far below 2^52
                let share = 100.0 * stats.max as f64 / crate::period::PERIOD_CYCLES as f64;
                println!(
                    "{:<30} worst {} instructions = {share:.1} % of the {} cycles of a 1 kHz period \
                     at 168 MHz (at 1 cycle per instruction)",
                    "",
                    stats.max,
                    crate::period::PERIOD_CYCLES
                );
            }
            // The periods with a change pending or swapped in, against a 10 kHz period:
            // the build (`AppConfig::new`) is the idle task's, not in these.
            if image == Image::M4 && kind.ticks() && kind != crate::period::Kind::Streaming {
                #[allow(clippy::cast_precision_loss)] // counts far below 2^52
                let share = 100.0 * stats.max as f64 / crate::period::PERIOD_CYCLES_10KHZ as f64;
                println!(
                    "{:<30} worst {} instructions = {share:.1} % of the {} cycles of a 10 kHz \
                     period at 168 MHz (at 1 cycle per instruction)",
                    "",
                    stats.max,
                    crate::period::PERIOD_CYCLES_10KHZ
                );
            }
            items.insert(
                name,
                Measured {
                    what: item.what,
                    board: board.machine(),
                    controller: Controller::SmcNdo.name(),
                    probe: item.probe,
                    stats,
                    budget_max: limit.map(|l| l.max).unwrap_or_default(),
                    goal,
                    goal_met: goal.map(|g| stats.max <= g),
                },
            );
        }
    }
    let mut estimator_stats: BTreeMap<&Path, Vec<Stats>> = BTreeMap::new();
    for item in &ESTIMATOR_ITEMS {
        let (board, path) = images.get(item.image);
        if !estimator_stats.contains_key(path) {
            let overhead = match overheads.get(path) {
                Some(o) => *o,
                None => calibrate::overhead(board, path, plugin, work)?,
            };
            let stats = crate::estimator::measure(board, path, plugin, overhead, work)?;
            estimator_stats.insert(path, stats);
        }
        let stats = *estimator_stats
            .get(path)
            .and_then(|s| s.get(item.run))
            .ok_or("estimator: run not measured")?;
        let limit = budget.items.get(item.name).copied();
        let goal = limit.and_then(|l| l.goal);
        let (verdict, goal_note, failure) = judge(&stats, limit);
        if let Some(f) = failure {
            failures.push(format!("{}: {f} ({})", item.name, budget_path.display()));
        }
        println!(
            "{:<30} {:>6} {:>9.1} {:>6}  {verdict:<18} {goal_note:<18} {}",
            item.name, stats.min, stats.mean, stats.max, item.what
        );
        items.insert(
            item.name.to_owned(),
            Measured {
                what: item.what,
                board: board.machine(),
                controller: "speed-estimator",
                probe: "estimator",
                stats,
                budget_max: limit.map(|l| l.max).unwrap_or_default(),
                goal,
                goal_met: goal.map(|g| stats.max <= g),
            },
        );
    }
    let accuracy = accuracy.ok_or("no micromath measurement")?;
    println!(
        "micromath outer loop vs the core's trig over {} reference steps: max |Δw_ref| = {:.3e} rad/s, \
         max |Δẇ_ref| = {:.3e} rad/s²",
        accuracy.replay_steps,
        accuracy.w_ref_max_abs_err_rad_s,
        accuracy.w_ref_dot_max_abs_err_rad_s2
    );
    if accuracy.w_ref_max_abs_err_rad_s > budget.micromath_w_ref_max_abs_err_rad_s
        || !accuracy.w_ref_max_abs_err_rad_s.is_finite()
    {
        failures.push(format!(
            "micromath w_ref error {:.3e} rad/s exceeds {:.3e}",
            accuracy.w_ref_max_abs_err_rad_s, budget.micromath_w_ref_max_abs_err_rad_s
        ));
    }
    let counts = Counts {
        format: 1,
        unit: "instructions per call, QEMU TCG plugin, marker overhead removed",
        command: "cargo xtask budget",
        items,
        micromath_vs_libm: accuracy,
    };
    let json = serde_json::to_string_pretty(&counts).map_err(|e| e.to_string())?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(out, json + "\n").map_err(|e| format!("{}: {e}", out.display()))?;
    // The SIL harness reads this file: check it with the harness's own reader.
    match ndo_smc_sil::verdict::budget::read_counts(out) {
        Ok(Some(c))
            if c.items.len() == ITEMS.len() + 2 * LINK_ITEMS.len() + ESTIMATOR_ITEMS.len() => {}
        other => return Err(format!("the SIL cannot read {}: {other:?}", out.display())),
    }
    println!(
        "counts written to {} (read back by the SIL's reader)",
        out.display()
    );
    if failures.is_empty() {
        Ok(())
    } else {
        Err(format!("budget exceeded:\n  {}", failures.join("\n  ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_remove_the_overhead_and_need_every_step() {
        let s = Stats::of(&[15, 25, 20], 5, 3);
        assert_eq!(
            s,
            Ok(Stats {
                calls: 3,
                min: 10,
                mean: 15.0,
                max: 20
            })
        );
        assert!(Stats::of(&[15, 25], 5, 3).is_err());
        assert!(Stats::of(&[], 5, 0).is_err());
    }

    #[test]
    fn the_committed_budget_covers_every_item_with_the_stated_goals() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../budget.toml");
        let b = read_budget(&path).unwrap_or_else(|e| panic!("{e}"));
        for item in &ITEMS {
            assert!(b.items.contains_key(item.name), "{}", item.name);
        }
        for item in &LINK_ITEMS {
            for suffix in ["m4f", "m0"] {
                let name = item.name(suffix);
                assert!(b.items.contains_key(&name), "{name}");
            }
        }
        for item in &ESTIMATOR_ITEMS {
            assert!(b.items.contains_key(item.name), "{}", item.name);
            let run = ndo_smc_pil_kernel::estimator::RUNS[item.run];
            let scalar = if item.name.contains("f32") {
                ndo_smc_pil_kernel::ScalarKind::F32
            } else {
                ndo_smc_pil_kernel::ScalarKind::I16F16
            };
            assert_eq!(run.scalar, scalar, "{}", item.name);
            assert!(item.name.contains(&run.kind.name().replace('-', "_")));
        }
        // The stated goals, recorded as goals.
        let goal = |k: &str| b.items.get(k).and_then(|i| i.goal);
        assert_eq!(goal("estimator_observer_f32_m4f"), Some(60));
        assert_eq!(goal("estimator_observer_i16f16_m0"), Some(600));
        assert_eq!(goal("smc_ndo_f32_m4f"), Some(300));
        assert_eq!(goal("smc_ndo_i16f16_m0"), Some(1500));
        assert_eq!(goal("outer_velocity_micromath_m4f"), Some(1500));
        assert_eq!(goal("outer_velocity_m4f"), Some(1500));
        // Half of a 1 kHz period at 168 MHz, for the worst control periods with requests.
        assert_eq!(goal("link_period_full_queue_m4f"), Some(84_000));
        assert_eq!(goal("link_period_mixed_m4f"), Some(84_000));
        // Where the goal is met, the enforced budget is the goal itself.
        assert_eq!(b.items.get("smc_ndo_f32_m4f").map(|i| i.max), Some(300));
    }

    #[test]
    fn over_budget_fails_and_an_unmet_goal_is_reported_but_does_not() {
        let stats = |max| Stats {
            calls: 1,
            min: max,
            mean: max as f64,
            max,
        };
        let b = |max, goal| Some(ItemBudget { max, goal });
        // At the budget: passes.
        assert_eq!(judge(&stats(300), b(300, Some(300))).2, None);
        // One over: fails, naming both numbers.
        let (v, _, f) = judge(&stats(301), b(300, Some(300)));
        assert_eq!(v, "OVER BUDGET 300");
        assert_eq!(f.as_deref(), Some("max 301 > budget 300"));
        // Within budget but above the goal: passes, and says so.
        let (_, g, f) = judge(&stats(6546), b(7200, Some(1500)));
        assert_eq!((g.as_str(), f), ("goal 1500 NOT MET", None));
        // No budget: fails.
        assert!(judge(&stats(1), None).2.is_some());
    }

    #[test]
    fn an_unknown_budget_key_is_rejected() {
        let err = toml::from_str::<BudgetFile>(
            "micromath_w_ref_max_abs_err_rad_s = 1.0\n[items.a]\nmax = 1\nslack = 2\n",
        );
        assert!(err.is_err());
    }
}
