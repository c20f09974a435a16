//! `ndo-smc-board-e2e`: boots the STM32F405 board image (feature `emulation`) on QEMU
//! `netduinoplus2` and drives it through the host library over USART2 on a loopback
//! TCP port. Exits non-zero if any check fails. `docs/emulation.md` lists the checks
//! and the stand-ins.

mod polarity;
mod restarts;

use std::process::ExitCode;
use std::thread;
use std::time::{Duration, Instant};

use ndo_smc_host::emulator::{self, Emulator};
use ndo_smc_host::protocol::{
    DriveState, FaultFlags, GainsWire, LawWire, ParamGroup, Params, ParamsSource, Rejection,
    Telemetry, TelemetryWire,
};
use ndo_smc_host::trace::fault_names;
use ndo_smc_host::{Client, ClientOptions, HostError, TcpTransport, Transport};

/// Command timeout set for the run \[s\].
const COMMAND_TIMEOUT_S: f32 = 2.0;

/// Bytes of noise sent in the flood check.
const JUNK_BYTES: usize = 8_000;

/// One check's outcome.
struct Outcome {
    failures: Vec<String>,
}

impl Outcome {
    fn check(&mut self, ok: bool, what: &str, detail: String) {
        println!("{} {what}: {detail}", if ok { "PASS" } else { "FAIL" });
        if !ok {
            self.failures.push(what.to_owned());
        }
    }
}

fn main() -> ExitCode {
    let start = Instant::now();
    let root = emulator::repo_root();
    eprintln!("==> building the emulation image");
    let image = match emulator::build_image(&root) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("board-e2e: {e}");
            return ExitCode::FAILURE;
        }
    };
    let built = start.elapsed();
    eprintln!(
        "==> booting {} on qemu-system-arm -M netduinoplus2",
        image.display()
    );
    let mut emu = match Emulator::boot(&image) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("board-e2e: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut outcome = Outcome {
        failures: Vec::new(),
    };
    let run_start = Instant::now();
    let result = emu.connect().and_then(|t| run(t, &mut outcome));
    let transport = match result {
        Ok(t) => Some(t),
        Err(e) => {
            outcome.check(false, "the run", e.to_string());
            None
        }
    };
    match emu.stack_depth() {
        Ok(Some(depth)) => outcome.check(
            depth < 8 * 1024,
            "stack depth (painted stack, QEMU monitor)",
            format!("{depth} bytes used below the top of SRAM"),
        ),
        Ok(None) => outcome.check(
            false,
            "stack depth",
            "not readable or over 16 KiB".to_owned(),
        ),
        Err(e) => outcome.check(false, "stack depth", e.to_string()),
    }
    // Last: a restart repaints the stack.
    if let Some(t) = transport
        && let Err(e) = restarts::restarts(t, &mut outcome)
    {
        outcome.check(false, "reboot and factory reset", e.to_string());
    }
    emu.stop();
    println!(
        "board-e2e: image build {:.1} s, emulated run {:.1} s, total {:.1} s",
        built.as_secs_f64(),
        run_start.elapsed().as_secs_f64(),
        start.elapsed().as_secs_f64()
    );
    if outcome.failures.is_empty() {
        println!("board-e2e: all checks passed");
        ExitCode::SUCCESS
    } else {
        println!("board-e2e: FAILED: {}", outcome.failures.join(", "));
        ExitCode::FAILURE
    }
}

fn telemetry(c: &mut Client<TcpTransport>) -> Result<Telemetry, HostError> {
    c.next_telemetry(Duration::from_secs(2))
}

/// Sends `w` every 10 ms for `seconds`; the last telemetry.
fn drive(c: &mut Client<TcpTransport>, w: [f32; 2], seconds: f64) -> Result<Telemetry, HostError> {
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        c.write(w, [0.0, 0.0])?;
        thread::sleep(Duration::from_millis(10));
        c.read()?;
    }
    telemetry(c)
}

fn run(transport: TcpTransport, o: &mut Outcome) -> Result<TcpTransport, HostError> {
    let options = ClientOptions {
        timeout: Duration::from_secs(2),
        record: true,
        ..ClientOptions::default()
    };
    let (mut c, id) = Client::connect(transport, options)?;
    o.check(
        id.board.as_str() == "stm32f405-qemu" && id.control_hz == 1000,
        "identify",
        format!(
            "board {}, firmware {}, protocol {}, {} Hz, parameters {:?}",
            id.board, id.firmware, id.protocol, id.control_hz, id.params
        ),
    );
    o.check(
        id.faults.has(FaultFlags::CRYSTAL_FAILED)
            && id.faults.has(FaultFlags::DEFAULT_PARAMS)
            && id.params == ParamsSource::DefaultsBlank,
        "start-up: no crystal in QEMU → HSI fallback reported; blank store → defaults reported",
        fault_names(id.faults),
    );

    // Parameters: set, read back.
    let gains = GainsWire {
        lambda: 20.0,
        switching_gain: 10.0,
        boundary_layer: 0.2,
        law: LawWire::BoundaryLayer,
    };
    c.set(Params::Gains(gains))?;
    let back = c.get(ParamGroup::Gains)?;
    o.check(
        back == Params::Gains(gains),
        "set and read back gains",
        format!("{back:?}"),
    );

    // A bad parameter: rejected by name, nothing changed.
    let before = c.get(ParamGroup::Robot)?;
    let Params::Robot(mut robot) = before else {
        return Err(HostError::Unexpected {
            what: "get robot".to_owned(),
            answer: format!("{before:?}"),
        });
    };
    robot.mass = -15.0;
    let rejected = c.set(Params::Robot(robot));
    let after = c.get(ParamGroup::Robot)?;
    let named = matches!(&rejected, Err(HostError::Rejected { reason: Rejection::Invalid(r), .. }) if r.contains("mass"));
    o.check(
        named && after == before,
        "bad parameter rejected with its name, nothing changed",
        format!("{rejected:?}"),
    );

    // Telemetry at 500 Hz for 2 s.
    c.set(Params::Telemetry(TelemetryWire { rate_hz: 500 }))?;
    c.take_telemetry();
    let window = Instant::now();
    while window.elapsed() < Duration::from_secs(2) {
        c.pump(Duration::from_millis(20))?;
    }
    let samples = c.take_telemetry();
    let secs = window.elapsed().as_secs_f64();
    let last = samples.last().copied().unwrap_or_default();
    let first = samples.first().copied().unwrap_or_default();
    // On the board's clock: one sample every 2 ms, so the span says how many it sent.
    let span_us = last.t_us.wrapping_sub(first.t_us);
    let sent = span_us / 2000 + 1;
    let received = u32::try_from(samples.len()).unwrap_or(u32::MAX);
    #[allow(clippy::cast_precision_loss)]
    let per_board_s = f64::from(received.saturating_sub(1)) * 1e6 / f64::from(span_us.max(1));
    #[allow(clippy::cast_precision_loss)]
    let per_wall_s = samples.len() as f64 / secs;
    let plausible = samples.iter().all(|t| {
        t.state == DriveState::Disarmed
            && t.w == [0.0, 0.0]
            && t.faults.has(FaultFlags::CRYSTAL_FAILED)
    });
    o.check(
        received >= 200
            && received + 1 >= sent
            && (495.0..=505.0).contains(&per_board_s)
            && plausible
            && last.link.telemetry_dropped == 0
            && c.counters().dropped == 0,
        "telemetry at 500 Hz",
        format!(
            "{received} frames received of {sent} sent in {:.3} s of board time \
             ({per_board_s:.1} /s; {per_wall_s:.0} /s of wall time), board dropped {}, \
             host dropped {}, values plausible: {plausible}",
            f64::from(span_us) * 1e-6,
            last.link.telemetry_dropped,
            c.counters().dropped
        ),
    );
    c.set(Params::Telemetry(TelemetryWire { rate_hz: 100 }))?;

    // A longer command timeout: QEMU on a loaded host has been seen to hold the host's
    // frames back for over 0.5 s of board time.
    let Params::Safety(mut safety) = c.get(ParamGroup::Safety)? else {
        return Err(HostError::Unexpected {
            what: "get safety".to_owned(),
            answer: String::new(),
        });
    };
    safety.command_timeout_s = COMMAND_TIMEOUT_S;
    c.set(Params::Safety(safety))?;

    // Arm and drive.
    c.arm()?;
    let t = drive(&mut c, [5.0, 4.0], 1.5)?;
    o.check(
        t.state == DriveState::Running && (t.w[0] - 5.0).abs() < 0.5 && (t.w[1] - 4.0).abs() < 0.5,
        "arm and drive 5 / 4 rad/s",
        format!(
            "state {:?}, w {:?}, torque {:?}, d_hat {:?}, command age {} ms, references \
             refused {} (last: {:?}), requests accepted {}",
            t.state,
            t.w,
            t.torque,
            t.d_hat,
            t.command_age_ms,
            c.counters().references_refused,
            c.last_reference_refusal(),
            t.link.accepted
        ),
    );

    // Silence: ramp, then stop; timed on the board by the command age at the stop.
    let silent = Instant::now();
    let mut stopped = None;
    c.take_telemetry();
    while stopped.is_none() && silent.elapsed() < Duration::from_secs(20) {
        c.pump(Duration::from_millis(20))?;
        // The first sample that is not running, not the newest one.
        stopped = c
            .take_telemetry()
            .into_iter()
            .find(|t| t.state != DriveState::Running);
    }
    // The timeout, then 5 rad/s at 20 rad/s² (250 ms), then up to one 10 ms telemetry
    // period until the first sample that shows it.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let expected_ms = (COMMAND_TIMEOUT_S * 1000.0) as u16 + 250;
    match stopped {
        Some(t) => o.check(
            t.state == DriveState::LinkLost
                && (expected_ms..=expected_ms + 15).contains(&t.command_age_ms),
            "silence → ramp → stop",
            format!(
                "{:?} {} ms after the last reference (expected {expected_ms}), flags {}",
                t.state,
                t.command_age_ms,
                fault_names(t.faults)
            ),
        ),
        None => o.check(
            false,
            "silence → ramp → stop",
            "still running after 20 s".to_owned(),
        ),
    }
    let t = drive(&mut c, [5.0, 5.0], 0.3)?;
    o.check(
        t.state == DriveState::LinkLost && t.w_ref == [0.0, 0.0],
        "a late reference does not move it",
        format!(
            "{:?}, w_ref {:?}, refused by board: {}",
            t.state,
            t.w_ref,
            c.counters().references_refused
        ),
    );

    // A flood of junk changes nothing. The counters before it from a sample sent after an
    // answer (so after every earlier request was taken in): under load the host's
    // receive buffer holds samples from before the last requests.
    c.get(ParamGroup::Gains)?;
    let before = telemetry(&mut c)?;
    let nacks_before = c.counters().nacks;
    let mut junk = Vec::with_capacity(JUNK_BYTES);
    let mut x: u32 = 0x9E37_79B9;
    while junk.len() < JUNK_BYTES {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        junk.extend_from_slice(&x.to_le_bytes());
    }
    c.transport_mut().send(&junk)?;
    // QEMU's USART takes one byte per read of its data register: wait until the board
    // has taken them all in (its dropped count stops moving).
    // Twice the same count in a row: one still reading on a loaded host can pause.
    let mut seen = before.link.dropped;
    let mut still = 0;
    let settle = Instant::now();
    while still < 2 && settle.elapsed() < Duration::from_secs(20) {
        thread::sleep(Duration::from_millis(300));
        let now = telemetry(&mut c)?.link.dropped;
        still = if now == seen && now > before.link.dropped {
            still + 1
        } else {
            0
        };
        seen = now;
    }
    let gains_after = c.get(ParamGroup::Gains)?;
    let after = telemetry(&mut c)?;
    let nacks = c.counters().nacks - nacks_before;
    o.check(
        after.link.dropped > before.link.dropped
            && after.state == before.state
            && gains_after == Params::Gains(gains)
            && after.link.accepted == before.link.accepted + 1
            && nacks == 1,
        "junk bytes: dropped, counted, one NACK for the burst, nothing changed",
        format!(
            "{JUNK_BYTES} bytes: dropped {} → {}, accepted {} → {} (the one get after), \
             NACKs {nacks}, state {:?}",
            before.link.dropped,
            after.link.dropped,
            before.link.accepted,
            after.link.accepted,
            after.state
        ),
    );

    // Save while stopped (the emulated store is RAM: the record logic runs, no flash).
    let saved = c.save();
    o.check(
        matches!(saved, Ok(1)),
        "save parameters while stopped",
        format!("{saved:?}"),
    );

    // The host restarts: a new session is heard at once, and the board says its
    // parameters are the stored ones now, not the defaults it started with.
    let transport = c.into_transport();
    let (mut c, id) = Client::connect(transport, options)?;
    o.check(
        id.params == ParamsSource::Stored { generation: 1 },
        "after the save, Identify reports the stored parameters",
        format!("{:?}", id.params),
    );
    c.arm()?;
    let t = drive(&mut c, [2.0, 2.0], 0.5)?;
    o.check(
        t.state == DriveState::Running,
        "a restarted host (new session, sequence from 1) arms and drives",
        format!("{:?}, w {:?}", t.state, t.w),
    );
    c.disarm()?;

    // A coarse encoder, 1440 counts per wheel revolution (360 lines on the axle), set at
    // rest (the emulated wheels then carry it) with the estimator bandwidth recommended
    // for it (the default's is for 163 840 counts): arms and drives without an over-speed
    // fault, on the speed estimator's reading.
    let rest = Instant::now();
    while rest.elapsed() < Duration::from_millis(500) {
        c.pump(Duration::from_millis(20))?;
    }
    let Params::Encoder(mut encoder) = c.get(ParamGroup::Encoder)? else {
        return Err(HostError::Unexpected {
            what: "get encoder".to_owned(),
            answer: String::new(),
        });
    };
    let default_encoder = encoder;
    encoder.counts_per_rev = 1440;
    encoder.bandwidth = ndo_smc::EstimatorParams::recommended(1440, 1e-3).bandwidth;
    c.set(Params::Encoder(encoder))?;
    c.arm()?;
    let t = drive(&mut c, [5.0, 4.0], 1.5)?;
    o.check(
        t.state == DriveState::Running
            && (t.w[0] - 5.0).abs() < 0.5
            && (t.w[1] - 4.0).abs() < 0.5
            && !t.faults.has(FaultFlags::OVER_SPEED_RIGHT)
            && !t.faults.has(FaultFlags::OVER_SPEED_LEFT),
        "1440 counts per wheel revolution: arm and drive 5 / 4 rad/s",
        format!(
            "state {:?}, w {:?}, torque {:?}, flags {}",
            t.state,
            t.w,
            t.torque,
            fault_names(t.faults)
        ),
    );
    c.disarm()?;
    polarity::commissioning(&mut c, default_encoder, o)?;
    polarity::wrong_polarity(&mut c, default_encoder, o)?;
    Ok(c.into_transport())
}
