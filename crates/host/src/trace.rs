//! Telemetry as CSV, with the SIL trace's column names where the quantity is the same.

use std::io::Write;

use ndo_smc_protocol::link::{DriveState, FaultFlags, Telemetry};
use ndo_smc_sil::sim::trace::{
    ESTIMATE_COLUMNS, POSE_COLUMNS, SLIDING_COLUMNS, WHEEL_COLUMNS, join_columns,
};

use crate::kinematics::{Geometry, Odometry};

/// Column names, in order. Time, pose, wheel speeds, torques, s and d̂ carry the SIL
/// trace's names (its column groups, so the two cannot drift apart) and `identify` reads
/// such a log as it reads a SIL trace; the pose is the board's odometry integrated on the
/// host from the measured wheel speeds; the rest are the board's own.
pub const CSV_HEADER: [&str; 30] = join_columns(&[
    &POSE_COLUMNS,
    &WHEEL_COLUMNS,
    &["duty_r", "duty_l"],
    &SLIDING_COLUMNS,
    &ESTIMATE_COLUMNS,
    &[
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
    ],
]);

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

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_sil::identify::log::Log;

    /// A log written by [`CsvLog`] is one `identify` reads: the shared columns by name,
    /// the board's own ignored.
    #[test]
    fn a_telemetry_log_is_read_by_identify() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("board.csv");
        let file_out = std::fs::File::create(&file).unwrap();
        let mut log = CsvLog::new(file_out, crate::kinematics::TEST_GEOMETRY).unwrap();
        for k in 0..120u16 {
            let x = f32::from(k);
            log.push(&Telemetry {
                t_us: u32::from(k) * 1000,
                // Multiples of powers of two: exact in f32, in the CSV text and in f64.
                torque: [0.125 * x, -0.125 * x],
                w: [0.25 * x, -0.5 * x],
                ..Telemetry::default()
            })
            .unwrap();
        }
        log.finish().unwrap();
        let read = Log::read(&file).unwrap();
        assert_eq!(read.len(), 120);
        assert_eq!(read.t[1], 0.001);
        assert_eq!(read.torque[10], [1.25, -1.25]);
        assert_eq!(read.w[100], [25.0, -50.0]);
    }
}
