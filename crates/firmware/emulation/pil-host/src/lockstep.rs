//! Closed loop in lockstep: the control step runs in QEMU, the plant on the host.
//! Every period the SIL loop hands the observation to [`QemuLaw`], which sends it to
//! the image over QEMU's stdin and reads the output record back from its stdout;
//! the loop then steps the plant with that torque. The whole trajectory must be
//! bit-identical to the host SIL run of the same scenario with the host build of
//! the same control code.

use crate::board::{self, Board, TIME_LIMIT};
use crate::reference::{self, Tape};
use ndo_smc_pil_kernel::{INPUT_BYTES, OUTPUT_BYTES, Output, ScalarKind};
use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::sim::law::{ControlLaw, ControlOutput, Observation};
use std::io::{Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A [`ControlLaw`] whose step runs in the image. A broken channel cannot fail the
/// step (the loop has no error path); it is kept and reported after the run.
pub struct QemuLaw {
    stdin: Option<ChildStdin>,
    stdout: ChildStdout,
    scalar: ScalarKind,
    /// The image's law reads a speed estimator on the counts.
    estimated: bool,
    error: Option<String>,
}

impl QemuLaw {
    fn exchange(&mut self, obs: &Observation) -> Result<Output, String> {
        let stdin = self.stdin.as_mut().ok_or("stdin already closed")?;
        let bytes: [u8; INPUT_BYTES] = reference::input(obs).to_bytes();
        stdin
            .write_all(&bytes)
            .map_err(|e| format!("step {}: cannot send the observation: {e}", obs.k))?;
        let mut out = [0u8; OUTPUT_BYTES];
        self.stdout
            .read_exact(&mut out)
            .map_err(|e| format!("step {}: no output from the image: {e}", obs.k))?;
        Ok(Output::from_bytes(&out))
    }
}

impl ControlLaw for QemuLaw {
    fn step(&mut self, obs: &Observation) -> ControlOutput {
        if self.error.is_some() {
            return ControlOutput::default();
        }
        match self.exchange(obs) {
            Ok(o) => reference::control_output(&o, self.scalar, self.estimated),
            Err(e) => {
                self.error = Some(e);
                ControlOutput::default()
            }
        }
    }
}

/// Kills the child if the run takes longer than [`TIME_LIMIT`]; a blocked read on its
/// stdout then ends with end-of-file.
fn watchdog(child: Arc<Mutex<Child>>, done: Arc<AtomicBool>) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let started = Instant::now();
        while !done.load(Ordering::Relaxed) {
            if started.elapsed() > TIME_LIMIT {
                if let Ok(mut c) = child.lock() {
                    let _ = c.kill();
                }
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    })
}

/// Runs `controller`'s reference scenario (first `steps` periods) with the step in
/// QEMU; returns the tape and the wall time of the loop \[s\].
fn qemu_run(board: Board, image: &Path, r: &reference::Reference) -> Result<(Tape, f64), String> {
    let (mut child, stderr) =
        board::spawn_piped(board, image, &["lockstep"]).map_err(|e| e.to_string())?;
    let mut stdin = child.stdin.take().ok_or("QEMU has no stdin pipe")?;
    let stdout = child.stdout.take().ok_or("QEMU has no stdout pipe")?;
    let child = Arc::new(Mutex::new(child));
    let done = Arc::new(AtomicBool::new(false));
    let dog = watchdog(Arc::clone(&child), Arc::clone(&done));
    let header = r.header.to_bytes();
    let sent = stdin.write_all(&header);
    let mut law = QemuLaw {
        stdin: Some(stdin),
        stdout,
        scalar: r.header.scalar,
        estimated: r.header.estimator.is_some(),
        error: sent.err().map(|e| format!("cannot send the header: {e}")),
    };
    let started = Instant::now();
    let tape = reference::record(r, &mut law);
    let secs = started.elapsed().as_secs_f64();
    // End of input: the image finishes its loop and exits.
    drop(law.stdin.take());
    let status = loop {
        let polled = child.lock().map_err(|_| "watchdog panicked")?.try_wait();
        match polled.map_err(|e| e.to_string())? {
            Some(s) => break s,
            None => std::thread::sleep(Duration::from_millis(5)),
        }
    };
    done.store(true, Ordering::Relaxed);
    let _ = dog.join();
    let console = stderr.join().unwrap_or_default();
    if let Some(e) = law.error {
        return Err(format!("lockstep on {board}: {e}\n{console}"));
    }
    if !status.success() {
        return Err(format!("lockstep image failed on {board}:\n{console}"));
    }
    Ok((tape?, secs))
}

/// The first period where the two tapes differ, naming the signal, or `None`.
pub fn first_difference(host: &Tape, qemu: &Tape) -> Option<String> {
    if host.observations.len() != qemu.observations.len() {
        return Some(format!(
            "{} host periods but {} QEMU periods",
            host.observations.len(),
            qemu.observations.len()
        ));
    }
    let periods = host
        .observations
        .iter()
        .zip(&host.outputs)
        .zip(qemu.observations.iter().zip(&qemu.outputs));
    for (k, ((ho, hc), (qo, qc))) in periods.enumerate() {
        let obs = reference::observation_bits(ho)
            .into_iter()
            .zip(reference::observation_bits(qo))
            .find(|(a, b)| a.1 != b.1);
        if let Some(((name, a), (_, b))) = obs {
            return Some(format!(
                "period {k}: observation {name} differs: host {a:#010x}, QEMU {b:#010x}"
            ));
        }
        let out = reference::control_output_bits(hc)
            .into_iter()
            .zip(reference::control_output_bits(qc))
            .find(|(a, b)| a.1 != b.1);
        if let Some(((name, a), (_, b))) = out {
            return Some(format!(
                "period {k}: controller output {name} differs: host {a:#010x}, QEMU {b:#010x}"
            ));
        }
    }
    if host.trace_csv != qemu.trace_csv {
        let header = String::from_utf8_lossy(&host.trace_csv)
            .lines()
            .next()
            .unwrap_or_default()
            .to_owned();
        let (h, q) = (
            String::from_utf8_lossy(&host.trace_csv).into_owned(),
            String::from_utf8_lossy(&qemu.trace_csv).into_owned(),
        );
        let line = h.lines().zip(q.lines()).position(|(a, b)| a != b);
        return Some(match line {
            Some(n) => {
                let column = h
                    .lines()
                    .nth(n)
                    .zip(q.lines().nth(n))
                    .and_then(|(a, b)| a.split(',').zip(b.split(',')).position(|(x, y)| x != y))
                    .and_then(|c| header.split(',').nth(c))
                    .unwrap_or("?");
                format!(
                    "trace row {} differs first in column {column}",
                    n.saturating_sub(1)
                )
            }
            None => "the traces differ in length".to_owned(),
        });
    }
    None
}

/// The SIL metrics (spec §5) of both runs, side by side, for an image whose control
/// code differs from the host's on purpose (the micromath outer loop).
fn metrics_table(c: Controller, host: &Tape, qemu: &Tape) -> Result<String, String> {
    use ndo_smc_sil::verdict::metrics::{Metrics, MetricsConfig};
    let cfg = MetricsConfig::default();
    let h = Metrics::compute(&host.trace, &cfg).map_err(|e| e.to_string())?;
    let q = Metrics::compute(&qemu.trace, &cfg).map_err(|e| e.to_string())?;
    let rows = [
        ("dev_rms [m]", h.dev_rms, q.dev_rms),
        ("dev_max [m]", h.dev_max, q.dev_max),
        ("tv_u [N m/s]", h.tv_u, q.tv_u),
        ("hf_u [N m]", h.hf_u, q.hf_u),
        ("s_rms [rad/s]", h.s_rms, q.s_rms),
        ("energy_u2 [N² m² s]", h.energy_u2, q.energy_u2),
        (
            "t_conv [s]",
            h.t_conv.unwrap_or(f64::NAN),
            q.t_conv.unwrap_or(f64::NAN),
        ),
        (
            "ndo_rms [rad/s²]",
            h.ndo_rms.unwrap_or(f64::NAN),
            q.ndo_rms.unwrap_or(f64::NAN),
        ),
    ];
    let mut out = format!("metrics of {c}: host SIL run | run with the step in QEMU\n");
    for (name, a, b) in rows {
        out.push_str(&format!("  {name:<22} {a:>12.6e} | {b:>12.6e}\n"));
    }
    Ok(out)
}

/// How [`run`] runs the reference closed loop.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// The first this many periods only.
    pub steps: Option<usize>,
    /// The trajectories need not agree (an image built with other control code); the
    /// SIL metrics of both runs are printed instead.
    pub metrics_only: bool,
    /// Encoders of this many counts per wheel revolution fitted: the image's law reads
    /// the recommended speed estimator on the plant's counts, as the SIL's does.
    pub encoder: Option<u32>,
}

/// `lockstep`: each controller's reference closed loop with the step in QEMU, against
/// the host SIL run.
pub fn run(
    board: Board,
    image: &Path,
    controllers: &[Controller],
    options: &Options,
) -> Result<(), String> {
    for &c in controllers {
        let mut r = reference::load_with_encoder(c, options.encoder)?;
        if let Some(n) = options.steps {
            r.setup.steps = r.setup.steps.min(n);
        }
        let host = reference::host_run(&r)?;
        let (qemu, secs) = qemu_run(board, image, &r)?;
        if options.metrics_only {
            print!("{}", metrics_table(c, &host, &qemu)?);
            continue;
        }
        if let Some(d) = first_difference(&host, &qemu) {
            return Err(format!(
                "lockstep {c} on {board}: the closed loop with the step in QEMU is not \
                 bit-identical to the host SIL run: {d}"
            ));
        }
        let estimator = match r.header.estimator {
            Some(e) => format!(
                ", speed from the {} estimator at {} rad/s on {} counts/rev",
                e.kind.name(),
                e.bandwidth,
                e.counts_per_rev
            ),
            None => String::new(),
        };
        println!(
            "lockstep {c} on {board}: {} periods{estimator}, trajectory bit-identical to the \
             host SIL run ({:.0} steps/s)",
            r.setup.steps,
            r.setup.steps as f64 / secs
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc::VelocityController;
    use ndo_smc_pil_kernel::{Input, Law, Unmeasured, Visit, WireScalar, build};

    /// The kernel's law on the host behind the lockstep wire format, as the image runs
    /// it; `perturb`: one count added to the right wheel's counter from that period on.
    struct Wired<S: WireScalar, C: VelocityController<S>> {
        law: Law<S, C>,
        estimated: bool,
        perturb: Option<usize>,
    }

    impl<S: WireScalar, C: VelocityController<S>> ControlLaw for Wired<S, C> {
        fn step(&mut self, obs: &Observation) -> ControlOutput {
            let mut x = reference::input(obs);
            if self.perturb.is_some_and(|k| obs.k >= k) {
                x.counts.right = x.counts.right.wrapping_add(1);
            }
            let x = Input::from_bytes(&x.to_bytes());
            let out = self.law.step(&x, &mut Unmeasured);
            let out = Output::from_bytes(&out.to_bytes());
            reference::control_output(&out, S::KIND, self.estimated)
        }
    }

    /// The reference closed loop of `r` with the kernel's law behind the wire format.
    fn wired_run(r: &reference::Reference, perturb: Option<usize>) -> Tape {
        struct Run<'a>(&'a reference::Reference, Option<usize>);
        impl Visit for Run<'_> {
            type Out = Result<Tape, String>;
            fn visit<S: WireScalar, C: VelocityController<S>>(self, law: Law<S, C>) -> Self::Out {
                let mut wired = Wired {
                    law,
                    estimated: self.0.header.estimator.is_some(),
                    perturb: self.1,
                };
                reference::record(self.0, &mut wired)
            }
        }
        build(&r.header, Run(r, perturb))
            .unwrap_or_else(|e| panic!("{e}"))
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// With encoders fitted the kernel's law (estimator, then cascade) through the wire
    /// format is the SIL's `CoreLaw` bit for bit, in f32 and Q16.16; one count more on
    /// one wheel, from one period on, breaks the identity and the comparison says where.
    #[test]
    fn with_encoders_the_wired_kernel_is_the_sil_law_and_a_perturbed_count_is_found() {
        for c in [Controller::SmcNdo, Controller::SmcNdoFixed] {
            let mut r =
                reference::load_with_encoder(c, Some(4096)).unwrap_or_else(|e| panic!("{e}"));
            r.setup.steps = 1500;
            let e = r
                .header
                .estimator
                .unwrap_or_else(|| panic!("{c}: no estimator"));
            assert_eq!(
                (e.kind, e.counts_per_rev),
                (ndo_smc::EstimatorKind::Observer, 4096)
            );
            let host = reference::host_run(&r).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                host.outputs.iter().all(|o| o.w_estimate.is_none()),
                "the tape keeps the speed used"
            );
            assert_eq!(first_difference(&host, &wired_run(&r, None)), None, "{c}");
            let d = first_difference(&host, &wired_run(&r, Some(700))).unwrap_or_default();
            let period = d
                .strip_prefix("period ")
                .and_then(|t| t.split(':').next())
                .and_then(|k| k.parse::<usize>().ok());
            assert!(period.is_some_and(|k| k >= 700), "{c}: {d}");
        }
    }

    #[test]
    fn identical_tapes_have_no_difference_and_any_changed_bit_is_found() {
        let mut r = reference::load(Controller::SmcNdo).unwrap_or_else(|e| panic!("{e}"));
        r.setup.steps = 200;
        let host = reference::host_run(&r).unwrap_or_else(|e| panic!("{e}"));
        let again = reference::host_run(&r).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(first_difference(&host, &again), None);

        let mut q = reference::host_run(&r).unwrap_or_else(|e| panic!("{e}"));
        q.outputs[150].record.torque.left =
            f32::from_bits(q.outputs[150].record.torque.left.to_bits() ^ 1);
        let d = first_difference(&host, &q).unwrap_or_default();
        assert!(d.contains("period 150: controller output tau_l"), "{d}");

        let mut q = reference::host_run(&r).unwrap_or_else(|e| panic!("{e}"));
        q.observations[3].pose.theta = f32::from_bits(q.observations[3].pose.theta.to_bits() ^ 1);
        let d = first_difference(&host, &q).unwrap_or_default();
        assert!(d.contains("period 3: observation theta"), "{d}");

        let mut q = reference::host_run(&r).unwrap_or_else(|e| panic!("{e}"));
        let csv = String::from_utf8_lossy(&q.trace_csv).replacen("\n0.001,", "\n0.0011,", 1);
        q.trace_csv = csv.into_bytes();
        let d = first_difference(&host, &q).unwrap_or_default();
        assert!(d.contains("trace row 1 differs first in column t_s"), "{d}");
    }
}
