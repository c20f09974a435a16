//! `ndo-smc-ctl`: talk to an ndo-smc wheel-driver board over a serial port or TCP.

mod commission;
mod drive;
mod exit;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use ndo_smc_host::kinematics::Geometry;
use ndo_smc_host::protocol::{
    DriveState, FaultFlags, Identity, LATCHING_MASK, LINK_BAUD, LinkCounters, ParamGroup, Params,
    ParamsSource,
};
use ndo_smc_host::trace::{CsvLog, fault_names, state_name};
use ndo_smc_host::{
    Client, ClientOptions, HostError, SerialTransport, TcpTransport, Transport, emulator, faults,
    list_ports, load, port_details, profile, scenario, sim,
};

use exit::Failure;

#[derive(Parser)]
#[command(
    name = "ndo-smc-ctl",
    version,
    about = "Control and inspect an ndo-smc wheel-driver board"
)]
struct Cli {
    // The link's options come before the command (`ndo-smc-ctl --tcp ADDR info`), so that
    // `sim --help` and `ports --help` show only what those use.
    /// Serial port of the board (e.g. /dev/ttyUSB0), or its USB adapter's serial number
    /// (as `ports` lists it); or set NDO_SMC_PORT.
    #[arg(long, env = "NDO_SMC_PORT", conflicts_with = "tcp")]
    port: Option<String>,
    /// TCP address instead of a serial port (emulator or `sim`), e.g. 127.0.0.1:4000; or
    /// set NDO_SMC_TCP.
    #[arg(long, env = "NDO_SMC_TCP")]
    tcp: Option<String>,
    /// Baud rate [bit/s].
    #[arg(long, default_value_t = LINK_BAUD)]
    baud: u32,
    /// How long a request waits for its answer [ms].
    #[arg(long, default_value_t = 500)]
    timeout_ms: u64,
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// List serial ports, with USB vendor:product ids and serial numbers.
    Ports,
    /// Identify the board: firmware, protocol, control rate, where its parameters came from.
    Info,
    /// Enable the drive (from a zero reference). Refused until the wheels' polarity is
    /// confirmed (`commission`).
    Arm,
    /// First power-on: find which way each wheel counts under a small open-loop torque
    /// (one wheel at a time, bounded in torque, time and speed; stops with the bridges
    /// safe on a fault, a lost link, the speed limit or Ctrl-C), set `encoder.invert`
    /// (and, where the two motors disagree, the left wheel's `motor.invert` with it) so
    /// that positive torque gives positive counts, estimate each wheel's inertia and
    /// friction, mark the polarity confirmed and save.
    Commission {
        /// Open-loop torque [N m] (the board allows at most 1).
        #[arg(long, default_value_t = ndo_smc_host::commission::Options::default().torque)]
        torque: f32,
        /// Each wheel's test [s] (the board allows at most 5).
        #[arg(long, default_value_t = ndo_smc_host::commission::Options::default().time_s)]
        time: f64,
        /// Stop a test when its wheel passes this speed [rad/s].
        #[arg(long, default_value_t = ndo_smc_host::commission::Options::default().max_speed)]
        max_speed: f64,
        /// Which wheels: right, left or both (the polarity is confirmed once both are).
        #[arg(long, value_enum, default_value_t = commission::WheelArg::Both)]
        wheel: commission::WheelArg,
        /// Do not save the parameters on the board (they are lost at its next restart).
        #[arg(long)]
        no_save: bool,
    },
    /// Stop driving (the configured safe output).
    Disarm,
    /// Stop driving and brake.
    Brake,
    /// Clear a latched fault or a link-loss stop (arming is refused while a fault is latched).
    Clear,
    /// Show the fault register: what is latched and what it means, the first fault since
    /// the last clear, counts since boot, and why the board last reset.
    Faults,
    /// Drive for a while: a body twist (--v, --omega) or wheel speeds (--wheels R L).
    Drive {
        /// Forward speed [m/s].
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        v: f64,
        /// Yaw rate [rad/s], counter-clockwise positive.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        omega: f64,
        /// Wheel speeds right, left [rad/s] instead of a twist.
        #[arg(long, num_args = 2, value_names = ["RIGHT", "LEFT"], allow_negative_numbers = true)]
        wheels: Option<Vec<f64>>,
        /// For how long [s].
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
        /// References per second.
        #[arg(long, default_value_t = 50.0)]
        rate: f64,
        /// Arm first.
        #[arg(long)]
        arm: bool,
    },
    /// Print parameter groups as TOML (all, or the ones named).
    Get {
        /// robot, motor, encoder, gains, observer, safety, telemetry.
        groups: Vec<String>,
    },
    /// Set parameters: `section.field=value`, e.g. gains.lambda=20 safety.link_loss=hold-zero.
    Set {
        /// Assignments.
        #[arg(required = true)]
        assignments: Vec<String>,
    },
    /// Save the running parameters on the board (disarm first).
    Save,
    /// Restart the board (disarm first); it starts from its stored parameters.
    Reboot,
    /// Erase the board's stored parameters and restart it on the defaults (disarm first).
    FactoryReset,
    /// Set parameters from a TOML file: tables robot, motor, encoder, gains, observer,
    /// safety, telemetry (`ndo-smc-sil board-params` writes one), or a SIL scenario (its
    /// robot's nominal model and its [smc_ndo] gains).
    Load {
        /// The file.
        file: PathBuf,
        /// The scenario's robot (default: its first preset); scenarios only.
        #[arg(long, value_name = "NAME")]
        preset: Option<String>,
    },
    /// Record telemetry to CSV.
    Log {
        /// Output file.
        #[arg(long)]
        csv: PathBuf,
        /// For how long [s].
        #[arg(long, default_value_t = 5.0)]
        seconds: f64,
    },
    /// Play a timed profile (CSV: t_s and w_r_rad_s, w_l_rad_s or v_m_s, omega_rad_s).
    Play {
        /// The profile.
        file: PathBuf,
        /// Arm first.
        #[arg(long)]
        arm: bool,
        /// References per second.
        #[arg(long, default_value_t = 50.0)]
        rate: f64,
        /// Also record the telemetry while playing, to this CSV (the `log` format, which
        /// `ndo-smc-sil identify --log` reads; set `telemetry.rate_hz` to 500 first).
        #[arg(long, value_name = "FILE")]
        log: Option<PathBuf>,
    },
    /// Run a simulated board (the firmware's service on the host) on a TCP port.
    Sim {
        /// Address to listen on.
        #[arg(long, default_value = "127.0.0.1:4000")]
        listen: String,
    },
    /// Boot the board image on QEMU netduinoplus2 (an STM32F405) with its USART2 on a
    /// loopback TCP port (builds the emulation image from this repository first; needs
    /// qemu-system-arm). Runs until stopped (Ctrl-C).
    Emulate {
        /// Loopback port for the board's USART2 (the link option `--tcp 127.0.0.1:PORT` then
        /// talks to it).
        #[arg(long, default_value_t = 4000)]
        port: u16,
        /// A prebuilt emulation image instead of building one.
        #[arg(long, value_name = "FILE")]
        image: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::from(exit::OK),
        Err(e) => {
            eprintln!("ndo-smc-ctl: {e}");
            ExitCode::from(e.code())
        }
    }
}

fn run(cli: &Cli) -> Result<(), Failure> {
    match &cli.command {
        Cmd::Ports => {
            let ports = port_details();
            if ports.is_empty() {
                println!("no serial ports found");
            }
            for p in ports {
                println!("{p}");
            }
            return Ok(());
        }
        Cmd::Sim { listen } => return Ok(serve_sim(listen)?),
        Cmd::Emulate { port, image } => return Ok(emulate(*port, image.as_deref())?),
        _ => {}
    }
    let transport = open(cli)?;
    let options = ClientOptions {
        timeout: Duration::from_millis(cli.timeout_ms),
        record: matches!(
            cli.command,
            Cmd::Log { .. } | Cmd::Play { log: Some(_), .. } | Cmd::Commission { .. }
        ),
        ..ClientOptions::default()
    };
    let (mut client, identity) = Client::connect(transport, options)?;
    if matches!(
        cli.command,
        Cmd::Info | Cmd::Arm | Cmd::Drive { .. } | Cmd::Play { .. } | Cmd::Commission { .. }
    ) {
        report_state(&mut client, &identity, matches!(cli.command, Cmd::Info))?;
    }
    match &cli.command {
        Cmd::Info => print_identity(&identity),
        Cmd::Arm => client.arm()?,
        Cmd::Commission {
            torque,
            time,
            max_speed,
            wheel,
            no_save,
        } => {
            let options = ndo_smc_host::commission::Options {
                torque: *torque,
                time_s: *time,
                max_speed: *max_speed,
                wheels: (*wheel).into(),
                save: !no_save,
            };
            commission::run(&mut client, &options)?;
        }
        Cmd::Disarm => client.disarm()?,
        Cmd::Brake => client.brake()?,
        Cmd::Clear => client.clear_faults()?,
        Cmd::Faults => print!("{}", faults::report_text(&client.faults()?)),
        Cmd::Reboot => {
            client.reboot()?;
            println!("restarting");
        }
        Cmd::FactoryReset => {
            client.factory_reset()?;
            println!("stored parameters erased; restarting on the defaults");
        }
        Cmd::Drive {
            v,
            omega,
            wheels,
            seconds,
            rate,
            arm,
        } => {
            let w = match wheels {
                Some(w) => [w[0], w[1]],
                None => geometry(&mut client)?.wheels(*v, *omega),
            };
            if *arm {
                client.arm()?;
            }
            let steps = [profile::Step { t_s: 0.0, w }];
            drive::play(&mut client, &steps, *seconds, *rate, None)?;
        }
        Cmd::Get { groups } => {
            let groups = if groups.is_empty() {
                ParamGroup::ALL.to_vec()
            } else {
                groups
                    .iter()
                    .map(|g| {
                        load::group_named(g).ok_or_else(|| {
                            Failure::Usage(format!(
                                "get: unknown group {g} (robot, motor, encoder, gains, observer, safety, telemetry)"
                            ))
                        })
                    })
                    .collect::<Result<_, _>>()?
            };
            let mut doc = toml::Table::new();
            for g in groups {
                let p = client.get(g)?;
                let table = load::to_table(&p).map_err(|e| file_error("get", e))?;
                doc.insert(load::section_of(g).to_owned(), toml::Value::Table(table));
            }
            print!("{doc}");
        }
        Cmd::Set { assignments } => {
            let mut doc = toml::Table::new();
            for a in assignments {
                let usage = || Failure::Usage(format!("set {a}: expected section.field=value"));
                let (path, value) = a.split_once('=').ok_or_else(usage)?;
                let (section, field) = path.split_once('.').ok_or_else(usage)?;
                // A TOML value if it parses as one (numbers, booleans), else a string.
                let value = toml::from_str::<toml::Table>(&format!("v = {value}"))
                    .ok()
                    .and_then(|mut t| t.remove("v"))
                    .unwrap_or_else(|| toml::Value::String(value.to_owned()));
                doc.entry(section.to_owned())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .map(|t| t.insert(field.to_owned(), value));
            }
            apply_file(&mut client, &doc, "command line")?;
        }
        Cmd::Save => {
            let generation = client.save()?;
            println!("saved (generation {generation})");
        }
        Cmd::Load { file, preset } => {
            let name = file.display().to_string();
            let text =
                std::fs::read_to_string(file).map_err(|e| file_error(&name, e.to_string()))?;
            let doc: toml::Table =
                toml::from_str(&text).map_err(|e| file_error(&name, e.to_string()))?;
            let doc = if scenario::is_scenario(&doc) {
                scenario::board_tables(file, preset.as_deref()).map_err(|e| file_error(&name, e))?
            } else if preset.is_some() {
                return Err(Failure::Usage(format!(
                    "--preset: {name} is a board parameter file, not a scenario"
                )));
            } else {
                doc
            };
            apply_file(&mut client, &doc, &name)?;
        }
        Cmd::Log { csv, seconds } => {
            let name = csv.display().to_string();
            let geometry = geometry(&mut client)?;
            let file = std::fs::File::create(csv).map_err(|e| file_error(&name, e.to_string()))?;
            let mut log =
                CsvLog::new(file, geometry).map_err(|e| file_error(&name, e.to_string()))?;
            client.take_telemetry();
            let start = Instant::now();
            let mut rows = 0u64;
            let mut last = None;
            while start.elapsed().as_secs_f64() < *seconds {
                client.pump(Duration::from_millis(20))?;
                for t in client.take_telemetry() {
                    log.push(&t).map_err(|e| file_error(&name, e.to_string()))?;
                    rows += 1;
                    last = Some(t);
                }
            }
            log.finish().map_err(|e| file_error(&name, e.to_string()))?;
            let secs = start.elapsed().as_secs_f64();
            #[allow(clippy::cast_precision_loss)]
            let rate = rows as f64 / secs;
            println!("{rows} samples in {secs:.2} s ({rate:.1} /s) to {name}");
            if let Some(t) = last {
                println!(
                    "board counters: {}; host dropped {}",
                    link_counters(&t.link),
                    client.counters().dropped
                );
            }
        }
        Cmd::Play {
            file,
            arm,
            rate,
            log,
        } => {
            let name = file.display().to_string();
            let text =
                std::fs::read_to_string(file).map_err(|e| file_error(&name, e.to_string()))?;
            let geometry = geometry(&mut client)?;
            let steps = profile::parse(&text, &geometry).map_err(|e| file_error(&name, e))?;
            let mut recording = match log {
                Some(path) => {
                    let log_name = path.display().to_string();
                    let f = std::fs::File::create(path)
                        .map_err(|e| file_error(&log_name, e.to_string()))?;
                    let csv = CsvLog::new(f, geometry)
                        .map_err(|e| file_error(&log_name, e.to_string()))?;
                    Some((csv, log_name))
                }
                None => None,
            };
            if *arm {
                client.arm()?;
            }
            client.take_telemetry();
            let end = steps.last().map_or(0.0, |s| s.t_s) + 1.0 / rate;
            drive::play(&mut client, &steps, end, *rate, recording.as_mut())?;
            if let Some((csv, log_name)) = recording {
                let rows = csv.rows();
                csv.finish()
                    .map_err(|e| file_error(&log_name, e.to_string()))?;
                println!("{rows} telemetry samples to {log_name}");
            }
        }
        Cmd::Ports | Cmd::Sim { .. } | Cmd::Emulate { .. } => {}
    }
    Ok(())
}

/// How long a TCP connection is retried while nothing listens yet.
const TCP_START_WAIT: Duration = Duration::from_secs(2);

fn open(cli: &Cli) -> Result<Box<dyn Transport>, HostError> {
    match (&cli.tcp, &cli.port) {
        (Some(addr), _) => {
            // A board just started (`ndo-smc-ctl sim &`, the emulator) may not listen yet.
            let deadline = Instant::now() + TCP_START_WAIT;
            loop {
                match TcpTransport::connect(addr) {
                    Ok(t) => return Ok(Box::new(t)),
                    Err(_) if Instant::now() < deadline => {
                        std::thread::sleep(Duration::from_millis(50));
                    }
                    Err(e) => return Err(e),
                }
            }
        }
        (None, Some(port)) => Ok(Box::new(SerialTransport::open(port, cli.baud)?)),
        (None, None) => Err(HostError::Port {
            port: "(none given)".to_owned(),
            reason: "pass --port PATH or --tcp ADDR before the command, or set NDO_SMC_PORT or NDO_SMC_TCP".to_owned(),
            available: {
                let p = list_ports();
                if p.is_empty() {
                    "none".to_owned()
                } else {
                    p.join(", ")
                }
            },
        }),
    }
}

fn file_error(path: &str, reason: String) -> HostError {
    HostError::File {
        path: path.to_owned(),
        reason,
    }
}

fn geometry<T: Transport>(client: &mut Client<T>) -> Result<Geometry, HostError> {
    match client.get(ParamGroup::Robot)? {
        Params::Robot(r) => Ok(Geometry::from(&r)),
        other => Err(HostError::Unexpected {
            what: "get robot".to_owned(),
            answer: format!("{other:?}"),
        }),
    }
}

/// Sends each group the document sets, merged over the board's current values, in
/// dependency order. Every table is checked before anything is sent; a group the board
/// rejects stops the rest (the groups before it stay applied, and are named).
fn apply_file<T: Transport>(
    client: &mut Client<T>,
    doc: &toml::Table,
    name: &str,
) -> Result<(), HostError> {
    let mut merged = Vec::new();
    for (group, table) in load::groups(doc).map_err(|e| file_error(name, e))? {
        let section = load::section_of(group);
        let current = client.get(group)?;
        merged.push((
            section,
            load::merge(&current, section, table).map_err(|e| file_error(name, e))?,
        ));
    }
    for (section, params) in merged {
        client.set(params)?;
        println!("[{section}] set");
    }
    Ok(())
}

/// What the board is doing as this host connects (it may be one left faulted or stopped
/// by an earlier run): printed by `info`, and a warning before `arm`, `drive` and `play`
/// when it is not simply disarmed. Waits for up to three telemetry periods.
fn report_state<T: Transport>(
    client: &mut Client<T>,
    identity: &Identity,
    always: bool,
) -> Result<(), HostError> {
    if identity.telemetry_hz == 0 {
        return Ok(());
    }
    let wait = Duration::from_secs_f64(3.0 / f64::from(identity.telemetry_hz))
        .max(Duration::from_millis(100));
    let Ok(t) = client.next_telemetry(wait) else {
        return Ok(());
    };
    let latched = t.faults.0 & LATCHING_MASK;
    let state = format!(
        "{}{}",
        state_name(t.state),
        if latched == 0 {
            String::new()
        } else {
            format!(", faults {}", fault_names(FaultFlags(latched)))
        }
    );
    if always {
        println!("state      {state}");
        println!("link       {}", link_counters(&t.link));
    } else if t.state != DriveState::Disarmed || latched != 0 {
        eprintln!("ndo-smc-ctl: the board is {state} (from before this connection)");
    }
    Ok(())
}

/// The board's link counters in one line: frames and requests, then the UART's errors
/// and the receive DMA's laps.
fn link_counters(c: &LinkCounters) -> String {
    format!(
        "accepted {}, dropped {}, refused {}, queue full {}, telemetry dropped {}; \
         UART overrun {}, framing {}, noise {}, DMA laps {}",
        c.accepted,
        c.dropped,
        c.refused,
        c.queue_full,
        c.telemetry_dropped,
        c.uart_overrun,
        c.uart_framing,
        c.uart_noise,
        c.dma_laps
    )
}

fn print_identity(id: &Identity) {
    println!("board      {}", id.board);
    println!("firmware   {}", id.firmware);
    println!("protocol   {}", id.protocol);
    println!("control    {} Hz", id.control_hz);
    println!("telemetry  {} Hz", id.telemetry_hz);
    let source = match id.params {
        ParamsSource::Stored { generation } => format!("stored (generation {generation})"),
        ParamsSource::DefaultsBlank => "defaults (store blank)".to_owned(),
        ParamsSource::DefaultsCorrupt => "defaults (store corrupt)".to_owned(),
        ParamsSource::DefaultsInvalid => "defaults (stored parameters rejected)".to_owned(),
    };
    println!("parameters {source}");
    let faults = fault_names(id.faults);
    println!(
        "start-up   {}",
        if faults.is_empty() { "ok" } else { &faults }
    );
}

fn serve_sim(listen: &str) -> Result<(), HostError> {
    let listener = std::net::TcpListener::bind(listen)?;
    eprintln!("simulated board on {listen} (Ctrl-C to stop)");
    // One board for every connection, so settings persist as on a real board (it is
    // paused while no host is connected).
    let mut board = sim::SimBoard::new();
    loop {
        let (mut stream, peer) = listener.accept()?;
        stream.set_nodelay(true)?;
        eprintln!("host connected from {peer}");
        if let Err(e) = board.serve(&mut stream, 1.0, None) {
            eprintln!("connection ended: {e}");
        }
    }
}

fn emulate(port: u16, image: Option<&std::path::Path>) -> Result<(), HostError> {
    let image = match image {
        Some(i) => i.to_path_buf(),
        None => emulator::build_image(&emulator::repo_root())?,
    };
    // The guest starts at once, as a powered board does before its host connects.
    let mut emu = emulator::Emulator::boot_on(&image, port, false)?;
    eprintln!(
        "board image {} on QEMU netduinoplus2, USART2 on 127.0.0.1:{port} (Ctrl-C to stop)",
        image
            .canonicalize()
            .unwrap_or_else(|_| image.clone())
            .display()
    );
    let status = emu.wait()?;
    Err(HostError::Io(std::io::Error::other(format!(
        "QEMU ended: {status}"
    ))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn sim_help_shows_only_what_sim_uses_and_the_link_options_come_first() {
        let mut cmd = Cli::command();
        cmd.build();
        let sim = cmd.find_subcommand_mut("sim").unwrap();
        let help = sim.render_long_help().to_string();
        assert!(help.contains("--listen"), "{help}");
        for other in ["--port", "--tcp", "--baud", "--timeout-ms"] {
            assert!(!help.contains(other), "{other} in sim --help:\n{help}");
        }
        let emulate = cmd.find_subcommand_mut("emulate").unwrap();
        let help = emulate.render_long_help().to_string();
        assert!(
            help.contains("--port") && help.contains("--image"),
            "{help}"
        );
        assert!(
            !help.contains("--baud") && !help.contains("--timeout-ms"),
            "{help}"
        );
        let c = Cli::try_parse_from(["ndo-smc-ctl", "emulate", "--port", "4100"]).unwrap();
        assert!(matches!(
            c.command,
            Cmd::Emulate {
                port: 4100,
                image: None
            }
        ));
        assert!(Cli::try_parse_from(["ndo-smc-ctl", "emulate", "--port", "70000"]).is_err());
        let c = Cli::try_parse_from(["ndo-smc-ctl", "--tcp", "127.0.0.1:4000", "info"]).unwrap();
        assert_eq!(c.tcp.as_deref(), Some("127.0.0.1:4000"));
        let c = Cli::try_parse_from([
            "ndo-smc-ctl",
            "commission",
            "--wheel",
            "left",
            "--torque",
            "0.5",
            "--no-save",
        ])
        .unwrap();
        assert!(matches!(
            c.command,
            Cmd::Commission {
                wheel: commission::WheelArg::Left,
                no_save: true,
                ..
            }
        ));
        let Cmd::Commission {
            torque,
            time,
            max_speed,
            ..
        } = Cli::try_parse_from(["ndo-smc-ctl", "commission"])
            .unwrap()
            .command
        else {
            panic!("not commission")
        };
        assert_eq!((torque, time, max_speed), (0.3, 1.5, 5.0));
        assert!(Cli::try_parse_from(["ndo-smc-ctl", "commission", "--wheel", "middle"]).is_err());
        let c = Cli::try_parse_from(["ndo-smc-ctl", "load", "my.toml", "--preset", "bot"]).unwrap();
        assert!(matches!(c.command, Cmd::Load { preset: Some(ref p), .. } if p == "bot"));
    }
}
