//! The command line: the link's options, then one command.

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use ndo_smc_host::protocol::LINK_BAUD;

use crate::commission;

#[derive(Parser)]
#[command(
    name = "ndo-smc-ctl",
    version,
    about = "Control and inspect an ndo-smc wheel-driver board"
)]
pub struct Cli {
    // The link's options come before the command (`ndo-smc-ctl --tcp ADDR info`), so that
    // `sim --help` and `ports --help` show only what those use.
    /// Serial port of the board (e.g. /dev/ttyUSB0), or its USB adapter's serial number
    /// (as `ports` lists it); or set NDO_SMC_PORT.
    #[arg(long, env = "NDO_SMC_PORT", conflicts_with = "tcp")]
    pub port: Option<String>,
    /// TCP address instead of a serial port (emulator or `sim`), e.g. 127.0.0.1:4000; or
    /// set NDO_SMC_TCP.
    #[arg(long, env = "NDO_SMC_TCP")]
    pub tcp: Option<String>,
    /// Baud rate [bit/s].
    #[arg(long, default_value_t = LINK_BAUD)]
    pub baud: u32,
    /// How long a request waits for its answer [ms].
    #[arg(long, default_value_t = 500)]
    pub timeout_ms: u64,
    #[command(subcommand)]
    pub command: Cmd,
}

#[derive(Subcommand)]
pub enum Cmd {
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
