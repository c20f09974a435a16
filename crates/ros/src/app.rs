//! `main`'s body: parameters, backend, DDS, the loop, the report.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use ndo_smc_host::kinematics::Geometry;

use crate::backend::{self, Target};
use crate::cli::{Backend, Cli};
use crate::node::Driver;
use crate::{dds, params, topics};

/// Runs the node as `cli` says.
///
/// # Errors
/// A message naming what failed: a parameter, the board, DDS.
pub fn run(cli: &Cli) -> Result<(), String> {
    let loaded = params::load(cli.params.as_deref(), &cli.overrides).map_err(|e| e.to_string())?;
    if let Some(s) = cli.run_for
        && !(s.is_finite() && s > 0.0)
    {
        return Err(format!("--run-for {s}: expected seconds > 0"));
    }
    let target = match &cli.backend {
        Backend::Serial { port, baud } => Target::Serial {
            port: port.clone(),
            baud: *baud,
        },
        Backend::Tcp { address } => Target::Tcp(address.clone()),
        Backend::Sim { scenario, preset } => Target::Sim {
            scenario: scenario.clone(),
            preset: preset.clone(),
        },
    };
    let mut board = backend::connect(&target).map_err(|e| e.to_string())?;
    backend::set_telemetry_rate(&mut board.client, loaded.node.telemetry_rate_hz)
        .map_err(|e| format!("node.telemetry_rate_hz: {e}"))?;
    let geometry = backend::geometry(&mut board.client).map_err(|e| e.to_string())?;
    let hardware_id = format!(
        "{} firmware {}",
        board.identity.board.as_str(),
        board.identity.firmware.as_str()
    );

    let env = |k: &str| std::env::var(k).ok();
    let (domain, range) = dds::from_env(
        env("ROS_DOMAIN_ID").as_deref(),
        env("ROS_LOCALHOST_ONLY").as_deref(),
        env("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
    )
    .map_err(|e| e.to_string())?;
    let context = dds::context(domain, range).map_err(|e| e.to_string())?;
    let mut topics = topics::Topics::create(&context, &loaded.node).map_err(|e| e.to_string())?;
    eprintln!(
        "ndo-smc-ros: {hardware_id}, domain {domain}, {range:?}, telemetry {} Hz, odometry r = {} m, b = {} m",
        geometry.telemetry_hz,
        loaded
            .robot
            .as_ref()
            .map_or(f64::from(geometry.robot.wheel_radius), |r| r.wheel_radius),
        loaded
            .robot
            .as_ref()
            .map_or(f64::from(geometry.robot.track_width), |r| r.track_width),
    );

    let robot_geometry = loaded.robot.as_ref().map(|r| Geometry {
        wheel_radius: r.wheel_radius,
        track_width: r.track_width,
    });
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .map_err(|e| format!("signal handler: {e}"))?;
    let mut driver = Driver::new(loaded.node.clone(), &geometry, robot_geometry, hardware_id);
    let report = driver
        .run(
            &mut board,
            &mut topics,
            cli.arm,
            cli.run_for.map(Duration::from_secs_f64),
            &stop,
        )
        .map_err(|e| e.to_string())?;
    // Leave the drive safe.
    let _ = board.client.disarm();
    match report.latency {
        Some(l) => println!(
            "cmd_vel latency: median {:.0} us, p99 {:.0} us, max {:.0} us over {} commands",
            l.median_us, l.p99_us, l.max_us, l.count
        ),
        None => println!("cmd_vel latency: no /cmd_vel received"),
    }
    match report.odom_rate_hz() {
        Some(r) => println!(
            "odom: {} messages at {r:.3} Hz (set {} Hz)",
            report.odom_published, loaded.node.publish_rate_hz
        ),
        None => println!("odom: fewer than two messages published"),
    }
    Ok(())
}
