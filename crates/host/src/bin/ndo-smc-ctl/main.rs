//! `ndo-smc-ctl`: talk to an ndo-smc wheel-driver board over a serial port or TCP.
//!
//! `cli` is the command line; this file opens the link and runs a command; `show` prints
//! the board's identity and state; `drive`, `commission` and `serve` hold the longer
//! commands; `exit` maps failures to exit codes.

mod cli;
mod commission;
mod drive;
mod exit;
mod serve;
mod show;

use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use ndo_smc_host::kinematics::Geometry;
use ndo_smc_host::protocol::{ParamGroup, Params};
use ndo_smc_host::trace::CsvLog;
use ndo_smc_host::{
    Client, ClientOptions, HostError, SerialTransport, TcpTransport, Transport, faults, list_ports,
    load, port_details, profile, scenario,
};

use cli::{Cli, Cmd};
use exit::Failure;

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
        Cmd::Sim { listen } => return Ok(serve::serve_sim(listen)?),
        Cmd::Emulate { port, image } => return Ok(serve::emulate(*port, image.as_deref())?),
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
        show::report_state(&mut client, &identity, matches!(cli.command, Cmd::Info))?;
    }
    match &cli.command {
        Cmd::Info => show::print_identity(&identity),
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
                    show::link_counters(&t.link),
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
