//! Trace replay: the same inputs through the image in QEMU and through the host build
//! of the same kernel; the outputs must agree bit for bit. The host build is also
//! checked against the SIL harness's own outputs on the reference run, so that the
//! image is, transitively, bit-identical to the SIL.

use crate::board::{self, Board, Counter};
use crate::reference;
use crate::{calibrate, image, inputs};
use ndo_smc::VelocityController;
use ndo_smc_pil_kernel::{
    Header, INPUT_BYTES, Input, Law, OUTPUT_BYTES, Output, Probe, SIGNALS, ScalarKind, Unmeasured,
    Visit, WireScalar, build,
};
use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::sim::law::ControlOutput;
use std::path::{Path, PathBuf};

/// Where a replay's inputs come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The controller's inputs along the SIL reference run (40 000 periods), recorded by
    /// the SIL's own `replay::record_controller_inputs`.
    Reference,
    /// A SIL replay export (`<out>/replay/<preset>-<controller>.bin`) of the reference
    /// scenario's preset [`crate::reference::PRESET`].
    SilFile(PathBuf),
    /// Generated corner cases (signed zeros, subnormals, huge values) through the
    /// same controller: exercises sanitising, saturation and the large-argument trig.
    Corners,
}

/// Runs `inputs` through the host build of the kernel.
pub fn host_outputs(header: &Header, inputs: &[Input]) -> Result<Vec<Output>, String> {
    struct Host<'a>(&'a [Input]);
    impl Visit for Host<'_> {
        type Out = Vec<Output>;
        fn visit<S: WireScalar, C: VelocityController<S>>(self, mut law: Law<S, C>) -> Vec<Output> {
            self.0
                .iter()
                .map(|x| law.step(x, &mut Unmeasured))
                .collect()
        }
    }
    build(header, Host(inputs)).map_err(|e| format!("host build of the law: {e}"))
}

/// What one image run produced.
pub struct ImageRun {
    /// One output per input.
    pub outputs: Vec<Output>,
    /// Per-step instruction counts (marker overhead not yet removed), with a plugin.
    pub counts: Option<Vec<u64>>,
    /// Wall time of the QEMU run \[s\].
    pub secs: f64,
    /// What the image printed.
    pub console: String,
}

/// Writes `header` and `inputs` to a file under `work`, runs the image's replay on
/// it, and reads the outputs back (and the counts, with `plugin`).
pub fn run_image(
    board: Board,
    image: &Path,
    header: &Header,
    inputs: &[Input],
    work: &Path,
    tag: &str,
    plugin: Option<&Path>,
) -> Result<ImageRun, String> {
    let input = work.join(format!("replay-{board}-{tag}.in"));
    let output = work.join(format!("replay-{board}-{tag}.out"));
    let mut bytes = header.to_bytes().to_vec();
    bytes.extend(inputs.iter().flat_map(Input::to_bytes));
    std::fs::write(&input, bytes).map_err(|e| format!("cannot write {}: {e}", input.display()))?;
    let _ = std::fs::remove_file(&output);
    let counter = plugin
        .map(|plugin| -> Result<Counter, String> {
            let m = image::markers(image)?;
            Ok(Counter {
                plugin: plugin.to_owned(),
                begin: m.begin,
                end: m.end,
                out: work.join(format!("replay-{board}-{tag}.counts")),
            })
        })
        .transpose()?;
    if let Some(c) = &counter {
        let _ = std::fs::remove_file(&c.out);
    }
    let started = std::time::Instant::now();
    let args = [
        "replay",
        &*input.display().to_string(),
        &*output.display().to_string(),
    ];
    let run = board::run(board, image, &args, counter.as_ref()).map_err(|e| e.to_string())?;
    let secs = started.elapsed().as_secs_f64();
    if !run.success {
        return Err(format!(
            "the image failed on {board}:\n{}{}",
            run.stdout, run.stderr
        ));
    }
    let got = std::fs::read(&output).map_err(|e| format!("no output {}: {e}", output.display()))?;
    let outputs = decode(&got, inputs.len())?;
    let counts = counter
        .map(|c| calibrate::read_counts(&c.out))
        .transpose()?;
    Ok(ImageRun {
        outputs,
        counts,
        secs,
        console: run
            .stderr
            .lines()
            .filter(|l| l.starts_with("ndo-smc-pil"))
            .collect::<Vec<_>>()
            .join("\n"),
    })
}

/// Splits an output file into records; it must hold exactly `n`.
pub fn decode(bytes: &[u8], n: usize) -> Result<Vec<Output>, String> {
    let (records, rest) = bytes.as_chunks::<OUTPUT_BYTES>();
    if !rest.is_empty() || records.len() != n {
        return Err(format!(
            "output holds {} bytes; expected {n} records of {OUTPUT_BYTES} bytes (from {} input bytes)",
            bytes.len(),
            n * INPUT_BYTES
        ));
    }
    Ok(records.iter().map(Output::from_bytes).collect())
}

/// Formats one output word for a report: `f32` words as numbers, Q16.16 as its value.
fn show(word: u32, signal: usize, scalar: ScalarKind) -> String {
    let velocity_word = (9..17).contains(&signal);
    match (velocity_word, scalar) {
        (true, ScalarKind::I16F16) => {
            let q = ndo_smc::I16F16::from_bits(word.cast_signed());
            format!("{q} (raw {word:#010x})")
        }
        _ if signal == SIGNALS.len() - 1 => format!("{word:#04b}"),
        _ => format!("{:e} ({word:#010x})", f32::from_bits(word)),
    }
}

/// Checks the image's outputs against the host's, bit for bit; names the first
/// differing step and signal.
pub fn compare(
    host: &[Output],
    target: &[Output],
    inputs: &[Input],
    scalar: ScalarKind,
) -> Result<(), String> {
    if host.len() != target.len() {
        return Err(format!(
            "{} host outputs but {} target outputs",
            host.len(),
            target.len()
        ));
    }
    for (k, (h, t)) in host.iter().zip(target).enumerate() {
        if let Some(i) = (0..SIGNALS.len()).find(|&i| h.0.get(i) != t.0.get(i)) {
            let (hw, tw) = (
                h.0.get(i).copied().unwrap_or_default(),
                t.0.get(i).copied().unwrap_or_default(),
            );
            return Err(format!(
                "first mismatch at step {k}, signal {}: target {}, host {}; input {:?}",
                SIGNALS.get(i).unwrap_or(&"?"),
                show(tw, i, scalar),
                show(hw, i, scalar),
                inputs.get(k)
            ));
        }
    }
    Ok(())
}

/// Checks the host kernel's outputs against the SIL loop's own (its `CoreLaw`), so
/// that the kernel runs exactly what the harness runs.
pub fn check_against_sil(
    host: &[Output],
    sil: &[ControlOutput],
    header: &Header,
) -> Result<(), String> {
    if host.len() != sil.len() {
        return Err(format!(
            "{} kernel outputs but {} SIL outputs",
            host.len(),
            sil.len()
        ));
    }
    for (k, (h, s)) in host.iter().zip(sil).enumerate() {
        let mine = reference::control_output_bits(&reference::control_output(
            h,
            header.scalar,
            header.estimator.is_some(),
        ));
        let theirs = reference::control_output_bits(s);
        if let Some(((name, a), (_, b))) = mine.iter().zip(&theirs).find(|(a, b)| a.1 != b.1) {
            return Err(format!(
                "the host kernel differs from the SIL's CoreLaw at step {k}, signal {name}: \
                 kernel {a:#010x}, SIL {b:#010x}"
            ));
        }
    }
    Ok(())
}

/// A controller's replay inputs and header, with `probe`.
pub struct Prepared {
    /// Header with the chosen probe.
    pub header: Header,
    /// The inputs.
    pub inputs: Vec<Input>,
    /// The host kernel's outputs on them.
    pub host: Vec<Output>,
}

/// Loads `controller`'s reference run and its inputs from `source`; for the reference
/// source also checks the host kernel against the SIL's outputs.
pub fn prepare(controller: Controller, source: Source, probe: Probe) -> Result<Prepared, String> {
    let reference = reference::load(controller)?;
    let header = Header {
        probe,
        ..reference.header
    };
    let (observations, outputs) = match source {
        Source::Reference => {
            let tape = reference::host_run(&reference)?;
            (tape.observations, tape.outputs)
        }
        Source::SilFile(path) => reference::read_sil_replay(&path)?,
        Source::Corners => {
            let inputs = inputs::generate(reference.setup.steps, 20_250_930);
            let host = host_outputs(&header, &inputs)?;
            return Ok(Prepared {
                header,
                inputs,
                host,
            });
        }
    };
    let inputs: Vec<Input> = observations.iter().map(reference::input).collect();
    let host = host_outputs(&header, &inputs)?;
    check_against_sil(&host, &outputs, &header)?;
    let host = host_outputs(&header, &inputs)?;
    Ok(Prepared {
        header,
        inputs,
        host,
    })
}

/// `replay`: for each controller, the reference (or corner-case) inputs through the
/// image and the host; with `plugin`, also the per-step instruction counts.
pub fn run(
    board: Board,
    image: &Path,
    controllers: &[Controller],
    source: &Source,
    work: &Path,
    plugin: Option<&Path>,
    stack_max: Option<u32>,
) -> Result<(), String> {
    if matches!(source, Source::SilFile(_)) && controllers.len() != 1 {
        return Err("--sil-replay needs exactly one --controller (the file's)".into());
    }
    let overhead = match plugin {
        Some(p) => Some(calibrate::overhead(board, image, p, work)?),
        None => None,
    };
    for &c in controllers {
        let p = prepare(c, source.clone(), Probe::Step)?;
        let tag = match &source {
            Source::Reference => format!("{c}-reference"),
            Source::SilFile(_) => format!("{c}-silfile"),
            Source::Corners => format!("{c}-corners"),
        };
        let run = run_image(board, image, &p.header, &p.inputs, work, &tag, plugin)?;
        compare(&p.host, &run.outputs, &p.inputs, p.header.scalar)?;
        println!("{}", run.console);
        let what = match &source {
            Source::Reference => "reference-run inputs (host kernel = SIL CoreLaw, bit for bit)",
            Source::SilFile(_) => {
                "SIL-exported inputs (host kernel = exported outputs, bit for bit)"
            }
            Source::Corners => "corner-case inputs",
        };
        println!(
            "replay {c} on {board}: {} steps of {what} bit-identical to the host build \
             ({:.0} steps/s incl. QEMU start)",
            p.inputs.len(),
            p.inputs.len() as f64 / run.secs
        );
        if let Some(max) = stack_max {
            let used = crate::stack::parse(&run.console, "replay loop")?;
            crate::stack::check(board, "replay loop", used, max)?;
            println!(
                "  stack of the replay loop (step out of line + semihosting): {used} bytes (max {max})"
            );
        }
        if let (Some(counts), Some(overhead)) = (&run.counts, overhead) {
            let s = crate::stats::Stats::of(counts, overhead, p.inputs.len())?;
            println!(
                "  instructions per step (outer + velocity, overhead {overhead} removed): \
                 min {} mean {:.1} max {}",
                s.min, s.mean, s.max
            );
        }
    }
    Ok(())
}

/// The working directory's absolute path (QEMU opens files relative to its own cwd).
pub fn absolute(dir: &Path) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    std::path::absolute(dir).map_err(|e| format!("{}: {e}", dir.display()))
}

#[cfg(test)]
mod tests;
