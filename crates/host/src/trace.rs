//! Telemetry as CSV, with the SIL trace's column names where the quantity is the same.

use std::io::Write;

use ndo_smc_protocol::link::{DriveState, FaultFlags, Telemetry};

use crate::kinematics::{Geometry, Odometry};

/// Column names, in order. `t_s`, `x_m`, `y_m`, `theta_rad`, `w_*`, `w_ref_*`, `tau_*`,
/// `s_*`, `d_hat_*` are the SIL trace's (`crates/sil/src/trace.rs`); the pose is the
/// board's odometry integrated on the host from the measured wheel speeds; the rest
/// are the board's own.
pub const CSV_HEADER: [&str; 30] = [
    "t_s",
    "x_m",
    "y_m",
    "theta_rad",
    "w_r_rad_s",
    "w_l_rad_s",
    "w_ref_r_rad_s",
    "w_ref_l_rad_s",
    "tau_r_nm",
    "tau_l_nm",
    "duty_r",
    "duty_l",
    "s_r_rad_s",
    "s_l_rad_s",
    "d_hat_r_rad_s2",
    "d_hat_l_rad_s2",
    "count_r",
    "count_l",
    "state",
    "faults",
    "command_age_ms",
    "accepted",
    "dropped",
    "refused",
    "queue_full",
    "telemetry_dropped",
    "uart_overrun",
    "uart_framing",
    "uart_noise",
    "dma_laps",
];

/// Writes telemetry rows, time from the first sample (unwrapping the board's 32-bit
/// µs clock) and odometry integrated along.
pub struct CsvLog<W: Write> {
    out: csv::Writer<W>,
    geometry: Geometry,
    odometry: Odometry,
    start_us: Option<u32>,
    elapsed_us: u64,
    last_us: u32,
    rows: u64,
}

impl<W: Write> CsvLog<W> {
    /// A log with its header written.
    ///
    /// # Errors
    /// The writer's.
    pub fn new(out: W, geometry: Geometry) -> Result<Self, csv::Error> {
        let mut out = csv::Writer::from_writer(out);
        out.write_record(CSV_HEADER)?;
        Ok(Self {
            out,
            geometry,
            odometry: Odometry::default(),
            start_us: None,
            elapsed_us: 0,
            last_us: 0,
            rows: 0,
        })
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// One row.
    ///
    /// # Errors
    /// The writer's.
    pub fn push(&mut self, t: &Telemetry) -> Result<(), csv::Error> {
        let w = t.w.map(f64::from);
        if self.start_us.is_some() {
            let dt_us = t.t_us.wrapping_sub(self.last_us);
            self.elapsed_us += u64::from(dt_us);
            #[allow(clippy::cast_precision_loss)] // µs intervals
            let dt = f64::from(dt_us) * 1e-6;
            self.odometry.advance(&self.geometry, w, dt);
        } else {
            self.start_us = Some(t.t_us);
        }
        self.last_us = t.t_us;
        #[allow(clippy::cast_precision_loss)] // µs since start, exact below 2^53
        let t_s = self.elapsed_us as f64 * 1e-6;
        let f = |x: f32| x.to_string();
        let row = [
            format!("{t_s:.6}"),
            format!("{:.6}", self.odometry.x),
            format!("{:.6}", self.odometry.y),
            format!("{:.6}", self.odometry.theta),
            f(t.w[0]),
            f(t.w[1]),
            f(t.w_ref[0]),
            f(t.w_ref[1]),
            f(t.torque[0]),
            f(t.torque[1]),
            f(t.duty[0]),
            f(t.duty[1]),
            f(t.s[0]),
            f(t.s[1]),
            f(t.d_hat[0]),
            f(t.d_hat[1]),
            t.counts[0].to_string(),
            t.counts[1].to_string(),
            state_name(t.state).to_owned(),
            fault_names(t.faults),
            t.command_age_ms.to_string(),
            t.link.accepted.to_string(),
            t.link.dropped.to_string(),
            t.link.refused.to_string(),
            t.link.queue_full.to_string(),
            t.link.telemetry_dropped.to_string(),
            t.link.uart_overrun.to_string(),
            t.link.uart_framing.to_string(),
            t.link.uart_noise.to_string(),
            t.link.dma_laps.to_string(),
        ];
        self.out.write_record(&row)?;
        self.rows += 1;
        Ok(())
    }

    /// Flushes the file.
    ///
    /// # Errors
    /// The writer's.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// The drive state's name.
pub fn state_name(s: DriveState) -> &'static str {
    match s {
        DriveState::Disarmed => "disarmed",
        DriveState::Running => "running",
        DriveState::Faulted => "faulted",
        DriveState::LinkLost => "link_lost",
        DriveState::OpenLoop => "open_loop",
    }
}

/// The set flags' names joined by `|` (empty if none).
pub fn fault_names(f: FaultFlags) -> String {
    FaultFlags::NAMES
        .iter()
        .filter(|(bit, _)| f.has(*bit))
        .map(|(_, name)| *name)
        .collect::<Vec<_>>()
        .join("|")
}
