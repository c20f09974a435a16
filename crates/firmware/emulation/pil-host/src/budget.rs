//! The cycle budget: per-call instruction counts (min, mean, max) of the control
//! code on the emulated cores over the reference-run inputs, written to a counts
//! file and checked against the committed budget file.

mod counts;
mod items;

use crate::board::Board;
use crate::calibrate::{self, Counted};
use crate::replay::{self, Source};
pub use counts::Stats;
#[cfg(test)]
use counts::judge;
use counts::{Accuracy, Counts, Origin, Tally};
use items::{ESTIMATOR_ITEMS, ITEMS, LINK_ITEMS};
use ndo_smc_pil_kernel::Probe;
use ndo_smc_sil::controller::Controller;
use serde::Deserialize;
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

/// What every measurement runs with: the images, the plugin, the work folder, and the
/// marker overhead of each image, calibrated once.
struct Runs<'a> {
    images: &'a Images,
    plugin: &'a Path,
    work: &'a Path,
    known: BTreeMap<PathBuf, u64>,
}

impl Runs<'_> {
    fn of(&mut self, board: Board, image: &Path) -> Result<u64, String> {
        if let Some(o) = self.known.get(image) {
            return Ok(*o);
        }
        let o = calibrate::overhead(board, image, self.plugin, self.work)?;
        self.known.insert(image.to_owned(), o);
        Ok(o)
    }

    /// `image` on `board` under the counter, its overhead calibrated once.
    fn counted<'i>(&mut self, board: Board, image: &'i Path) -> Result<Counted<'i>, String>
    where
        Self: 'i,
    {
        Ok(Counted {
            board,
            image,
            plugin: self.plugin,
            work: self.work,
            overhead: self.of(board, image)?,
        })
    }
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
    let mut runs = Runs {
        images,
        plugin,
        work,
        known: BTreeMap::new(),
    };
    let mut tally = Tally::new(&budget, budget_path);
    let accuracy = replayed_items(&mut runs, &mut tally)?;
    link_items(&mut runs, &mut tally)?;
    estimator_items(&mut runs, &mut tally)?;
    println!(
        "micromath outer loop vs the core's trig over {} reference steps: max |Δw_ref| = {:.3e} rad/s, \
         max |Δẇ_ref| = {:.3e} rad/s²",
        accuracy.replay_steps,
        accuracy.w_ref_max_abs_err_rad_s,
        accuracy.w_ref_dot_max_abs_err_rad_s2
    );
    let Tally {
        items,
        mut failures,
        ..
    } = tally;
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

/// The replayed control steps ([`ITEMS`]), each checked against the host build (the
/// micromath image against the core's trig, by value); returns that accuracy.
fn replayed_items(runs: &mut Runs<'_>, tally: &mut Tally<'_>) -> Result<Accuracy, String> {
    let mut accuracy = None;
    for item in &ITEMS {
        let (board, image) = runs.images.get(item.image);
        let overhead = runs.of(board, image)?;
        let p = replay::prepare(item.controller, Source::Reference, item.probe)?;
        let run = replay::run_image(
            board,
            image,
            &p.header,
            &p.inputs,
            runs.work,
            item.name,
            Some(runs.plugin),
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
        let origin = Origin {
            what: item.what,
            board: board.machine(),
            controller: item.controller.name(),
            probe: match item.probe {
                Probe::Step => "outer+velocity",
                Probe::Velocity => "velocity",
                Probe::Outer => "outer",
            },
        };
        tally.add(item.name, stats, origin);
    }
    accuracy.ok_or_else(|| "no micromath measurement".to_owned())
}

/// The control period with the link on ([`LINK_ITEMS`]), on both images, with the
/// worst counts as shares of a 1 kHz and a 10 kHz period on the M4F.
fn link_items(runs: &mut Runs<'_>, tally: &mut Tally<'_>) -> Result<(), String> {
    for (image, suffix) in [(Image::M4, "m4f"), (Image::M0, "m0")] {
        let (board, path) = runs.images.get(image);
        let stats = crate::period::measure(&runs.counted(board, path)?)?;
        for ((item, stats), kind) in LINK_ITEMS.iter().zip(stats).zip(crate::period::Kind::ALL) {
            let origin = Origin {
                what: item.what,
                board: board.machine(),
                controller: Controller::SmcNdo.name(),
                probe: item.probe,
            };
            tally.add(&item.name(suffix), stats, origin);
            if image == Image::M4 {
                print_share(stats.max, crate::period::PERIOD_CYCLES, "1 kHz");
            }
            // The periods with a change pending or swapped in, against a 10 kHz period:
            // the build (`AppConfig::new`) is the idle task's, not in these.
            if image == Image::M4 && kind.ticks() && kind != crate::period::Kind::Streaming {
                print_share(stats.max, crate::period::PERIOD_CYCLES_10KHZ, "10 kHz");
            }
        }
    }
    Ok(())
}

/// The worst count as a share of a period of `cycles` at 168 MHz.
fn print_share(max: u64, cycles: u64, rate: &str) {
    #[allow(clippy::cast_precision_loss)] // counts far below 2^52
    let share = 100.0 * max as f64 / cycles as f64;
    println!(
        "{:<30} worst {max} instructions = {share:.1} % of the {cycles} cycles of a {rate} \
         period at 168 MHz (at 1 cycle per instruction)",
        ""
    );
}

/// The speed estimator ([`ESTIMATOR_ITEMS`]), one image run per image.
fn estimator_items(runs: &mut Runs<'_>, tally: &mut Tally<'_>) -> Result<(), String> {
    let mut measured: BTreeMap<&Path, Vec<Stats>> = BTreeMap::new();
    for item in &ESTIMATOR_ITEMS {
        let (board, path) = runs.images.get(item.image);
        if !measured.contains_key(path) {
            let stats = crate::estimator::measure(&runs.counted(board, path)?)?;
            measured.insert(path, stats);
        }
        let stats = *measured
            .get(path)
            .and_then(|s| s.get(item.run))
            .ok_or("estimator: run not measured")?;
        let origin = Origin {
            what: item.what,
            board: board.machine(),
            controller: "speed-estimator",
            probe: "estimator",
        };
        tally.add(item.name, stats, origin);
    }
    Ok(())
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
