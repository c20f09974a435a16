//! The command line.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// A ROS 2 node for the ndo-smc wheel driver: /cmd_vel in; /odom, /tf, /joint_states
/// and /diagnostics out; over the board, the emulated board or the simulated board.
///
/// Honours ROS_DOMAIN_ID, and ROS_LOCALHOST_ONLY=1 or
/// ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (peers on this host only, over loopback).
#[derive(Debug, Parser)]
#[command(name = "ndo-smc-ros", version)]
pub struct Cli {
    /// Which board.
    #[command(subcommand)]
    pub backend: Backend,
    /// Parameter file: a `[node]` table, optionally a `[robot]` table (a scenario's
    /// robot table: its wheel radius and track width are the odometry's).
    #[arg(long, global = true, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override a `[node]` key, e.g. `--set cmd_vel_timeout_s=0.3` (repeatable).
    #[arg(long = "set", global = true, value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Arm the drive at start-up (an operator's decision on this machine; arming over
    /// ROS needs `allow_arming = true`).
    #[arg(long, global = true)]
    pub arm: bool,
    /// Stop after this many seconds and print what was measured.
    #[arg(long, global = true, value_name = "SECONDS")]
    pub run_for: Option<f64>,
}

/// The backends.
#[derive(Debug, Subcommand)]
pub enum Backend {
    /// The board over a serial port.
    Serial {
        /// The port, e.g. /dev/ttyUSB0.
        #[arg(long)]
        port: String,
        /// Line rate [bit/s].
        #[arg(long, default_value_t = 1_000_000)]
        baud: u32,
    },
    /// A board over TCP: the emulated board on QEMU, or `ndo-smc-ctl sim`.
    Tcp {
        /// HOST:PORT.
        address: String,
    },
    /// The simulated board (the firmware's service on the plant crate's robot, in real
    /// time) with a scenario's robot, terrain and SMC-NDO gains.
    Sim {
        /// The scenario file.
        #[arg(long)]
        scenario: PathBuf,
        /// `[robots.NAME]` or a built-in preset (default: the scenario's first).
        #[arg(long)]
        preset: Option<String>,
    },
}
