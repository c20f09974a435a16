//! `drive` and `play`: references at a fixed rate from a profile while the board is
//! watched, and the drive disarmed at the end whatever happened (the profile's end, the
//! board stopping on its own, an error, Ctrl-C), so that a run never leaves the board
//! armed and waiting for its link-loss timeout.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use ndo_smc_host::protocol::DriveState;
use ndo_smc_host::trace::{CsvLog, fault_names, state_name};
use ndo_smc_host::{Client, HostError, Transport, profile};

use crate::exit::Failure;

/// Set by Ctrl-C (SIGINT) or SIGTERM while a profile plays.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Routes Ctrl-C to [`INTERRUPTED`] instead of ending the process, so that the loop
/// can disarm first. Once per process; a second call is a no-op.
pub fn catch_interrupt() {
    static INSTALLED: AtomicBool = AtomicBool::new(false);
    if !INSTALLED.swap(true, Ordering::SeqCst)
        && let Err(e) = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst))
    {
        eprintln!("ndo-smc-ctl: Ctrl-C will not disarm first: {e}");
    }
}

/// The Ctrl-C flag, for loops of other commands (`commission`) that stop on it
/// themselves; installs the handler.
pub fn interrupt_flag() -> &'static AtomicBool {
    catch_interrupt();
    &INTERRUPTED
}

/// Plays `steps` for `seconds` at `rate` references per second (see [`watch`]), then
/// disarms and says so.
///
/// # Errors
/// [`Failure::BoardStopped`] if the board stopped driving on its own, a refusal if it
/// never drove, [`Failure::Interrupted`] on Ctrl-C, or the link's error.
pub fn play<T: Transport>(
    client: &mut Client<T>,
    steps: &[profile::Step],
    seconds: f64,
    rate: f64,
    log: Option<&mut (CsvLog<std::fs::File>, String)>,
) -> Result<(), Failure> {
    catch_interrupt();
    let outcome = watch(client, steps, seconds, rate, log);
    match client.disarm() {
        Ok(()) => println!("disarmed"),
        Err(e) if outcome.is_ok() => return Err(e.into()),
        Err(e) => eprintln!("ndo-smc-ctl: could not disarm: {e}"),
    }
    outcome
}

/// Sends the profile's references, prints the state once a second and, with `log`,
/// writes every telemetry sample to it. Ends early when the board stops on its own: it
/// reports a fault or a link-loss stop it was not in at the start of the run, or it is
/// disarmed after having driven; or on Ctrl-C.
fn watch<T: Transport>(
    client: &mut Client<T>,
    steps: &[profile::Step],
    seconds: f64,
    rate: f64,
    mut log: Option<&mut (CsvLog<std::fs::File>, String)>,
) -> Result<(), Failure> {
    let period = Duration::from_secs_f64(1.0 / rate.clamp(1.0, 1000.0));
    let start = Instant::now();
    let mut next = start;
    let mut printed = 0u64;
    let mut seen = 0u64;
    let mut drove = false;
    let mut first_state = None;
    while start.elapsed().as_secs_f64() < seconds {
        if INTERRUPTED.load(Ordering::SeqCst) {
            return Err(Failure::Interrupted);
        }
        let t = start.elapsed().as_secs_f64();
        #[allow(clippy::cast_possible_truncation)] // rad/s to the wire's f32
        let w = profile::at(steps, t).map(|x| x as f32);
        client.write(w, [0.0, 0.0])?;
        let latest = client.read()?;
        if let Some((csv, name)) = log.as_deref_mut() {
            for t in client.take_telemetry() {
                csv.push(&t).map_err(|e| HostError::File {
                    path: name.clone(),
                    reason: e.to_string(),
                })?;
            }
        }
        if let Some(sample) = latest.filter(|s| s.sequence != seen) {
            seen = sample.sequence;
            let tel = sample.telemetry;
            let first = *first_state.get_or_insert(tel.state);
            let stopped = match tel.state {
                DriveState::Running => {
                    drove = true;
                    false
                }
                // Only the latest sample is read: a stop may come without a running
                // sample seen before it.
                DriveState::Faulted | DriveState::LinkLost => tel.state != first || drove,
                // Someone else's open-loop test: not this run's drive.
                DriveState::Disarmed | DriveState::OpenLoop => drove,
            };
            if stopped {
                return Err(Failure::BoardStopped(format!(
                    "{} at t {t:.2} s, faults {}",
                    state_name(tel.state),
                    or_none(&fault_names(tel.faults))
                )));
            }
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let second = t as u64;
            if second >= printed {
                printed = second + 1;
                println!(
                    "t {t:5.2} s  {}  w {:7.3} {:7.3} rad/s  w_ref {:7.3} {:7.3}  {}",
                    state_name(tel.state),
                    tel.w[0],
                    tel.w[1],
                    tel.w_ref[0],
                    tel.w_ref[1],
                    fault_names(tel.faults)
                );
            }
        }
        next += period;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    if let Some(reason) = client.last_reference_refusal() {
        let refused = client.counters().references_refused;
        if !drove {
            return Err(HostError::Rejected {
                what: format!("all references ({refused}; arm first, or pass --arm)"),
                reason: reason.clone(),
            }
            .into());
        }
        eprintln!("ndo-smc-ctl: {refused} references refused; last: {reason}");
    }
    Ok(())
}

fn or_none(s: &str) -> &str {
    if s.is_empty() { "none" } else { s }
}
