//! The recorded closed-loop run: one row per control period `k`, stored as columns.
//!
//! Wheel-indexed columns are `[right, left]` (index 0 = R, 1 = L), as in the spec.

use std::io::Write;

/// Number of driven wheels.
pub const WHEELS: usize = 2;

/// Why a trace cannot be built or extended.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TraceError {
    /// The control period must be finite and positive.
    #[error("period_s must be finite and > 0 s, got {0}")]
    PeriodS(f64),
}

/// One control period's values, handed to [`Trace::push`].
///
/// `t` and `deviation` are not fields: the trace derives them (`t = k·T_s`,
/// deviation = ‖(x, y) − (x_r, y_r)‖) so that they cannot disagree with the rest.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TraceRow {
    /// Robot position x \[m\].
    pub x: f64,
    /// Robot position y \[m\].
    pub y: f64,
    /// Robot heading θ \[rad\].
    pub theta: f64,
    /// Reference position x_r \[m\].
    pub x_r: f64,
    /// Reference position y_r \[m\].
    pub y_r: f64,
    /// Reference heading θ_r \[rad\].
    pub theta_r: f64,
    /// The wheel speeds the controller read \[rad/s\], `[R, L]`: the sensor's, or the
    /// estimate from the encoder counts.
    pub w: [f64; WHEELS],
    /// The true wheel speeds \[rad/s\].
    pub w_true: [f64; WHEELS],
    /// Wheel-speed references w_d \[rad/s\].
    pub w_ref: [f64; WHEELS],
    /// Applied (clamped) wheel torques \[N m\].
    pub torque: [f64; WHEELS],
    /// Wheel torques before clamping \[N m\].
    pub torque_unsat: [f64; WHEELS],
    /// Sliding variable s = w − w_d \[rad/s\] (also logged for PI controllers).
    pub s: [f64; WHEELS],
    /// True lumped disturbance at the start of the period \[rad/s²\].
    pub d: [f64; WHEELS],
    /// Observer estimate d̂ \[rad/s²\]; 0 for controllers without an observer.
    pub d_hat: [f64; WHEELS],
    /// Terrain region index of the actual position at the start of the period.
    pub region: usize,
    /// Longitudinal pose error e_x in the robot frame \[m\].
    pub e_x: f64,
    /// Lateral pose error e_y in the robot frame \[m\].
    pub e_y: f64,
    /// Heading error e_θ, wrapped into \[−π, π) [rad\].
    pub e_theta: f64,
    /// Whether each wheel's torque was clamped at the limit this period.
    pub saturated: [bool; WHEELS],
}

/// A closed-loop run as columns; row `k` is control period `k`, at `t = k·period_s`.
///
/// All columns have the same length; they are public for reading, and only
/// [`Trace::push`] appends, which keeps them aligned.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    period_s: f64,
    has_observer: bool,
    /// Which columns [`Trace::push`] fills.
    columns: Columns,
    /// Time of the period start \[s\].
    pub t: Vec<f64>,
    /// Robot position x \[m\].
    pub x: Vec<f64>,
    /// Robot position y \[m\].
    pub y: Vec<f64>,
    /// Robot heading θ \[rad\].
    pub theta: Vec<f64>,
    /// Reference position x_r \[m\].
    pub x_r: Vec<f64>,
    /// Reference position y_r \[m\].
    pub y_r: Vec<f64>,
    /// Reference heading θ_r \[rad\].
    pub theta_r: Vec<f64>,
    /// The wheel speeds the controller read \[rad/s\] (measured or estimated).
    pub w: Vec<[f64; WHEELS]>,
    /// The true wheel speeds \[rad/s\].
    pub w_true: Vec<[f64; WHEELS]>,
    /// Wheel-speed references \[rad/s\].
    pub w_ref: Vec<[f64; WHEELS]>,
    /// Applied (clamped) torques \[N m\].
    pub torque: Vec<[f64; WHEELS]>,
    /// Torques before clamping \[N m\].
    pub torque_unsat: Vec<[f64; WHEELS]>,
    /// Sliding variable s = w − w_d \[rad/s\].
    pub s: Vec<[f64; WHEELS]>,
    /// True lumped disturbance at the period start \[rad/s²\].
    pub d: Vec<[f64; WHEELS]>,
    /// Observer estimate d̂ \[rad/s²\] (0 without an observer).
    pub d_hat: Vec<[f64; WHEELS]>,
    /// Terrain region index.
    pub region: Vec<usize>,
    /// Pose error e_x \[m\].
    pub e_x: Vec<f64>,
    /// Pose error e_y \[m\].
    pub e_y: Vec<f64>,
    /// Heading error e_θ \[rad\].
    pub e_theta: Vec<f64>,
    /// Distance from (x, y) to (x_r, y_r) \[m\].
    pub deviation: Vec<f64>,
    /// Torque clamped at the limit, per wheel.
    pub saturated: Vec<[bool; WHEELS]>,
    /// The periods in which the controller rejected its inputs (and gave its safe output).
    pub rejected: Rejected,
}

/// Which columns a trace records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum Columns {
    /// Every column.
    #[default]
    All,
    /// Only those [`Metrics::compute`](crate::verdict::metrics::Metrics::compute) reads:
    /// `t`, `w`, `w_true`, `torque`, `s`, `d`, `d_hat`, `e_x`, `e_y`, `e_theta`,
    /// `deviation`, `saturated`; the pose and reference columns, `w_ref`, `torque_unsat`
    /// and `region` stay empty.
    Metrics,
}

/// The periods of a run whose inputs the controller rejected: a loop that is blind, not
/// a controller that tracks badly.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rejected {
    /// How many periods.
    pub periods: usize,
    /// The first one.
    pub first_k: Option<usize>,
    /// Every input rejected in any of them.
    pub inputs: ndo_smc::InputFault,
}

impl Rejected {
    /// Counts period `k` with the inputs `fault` rejected (none: nothing to count).
    pub fn record(&mut self, k: usize, fault: ndo_smc::InputFault) {
        if fault.is_empty() {
            return;
        }
        self.periods += 1;
        self.first_k.get_or_insert(k);
        self.inputs |= fault;
    }
}

/// Time and pose: t \[s\], x, y \[m\], θ \[rad\]. A board's telemetry log (the host's
/// `CsvLog`) uses these names, and the ones below, for the same quantities.
pub const POSE_COLUMNS: [&str; 4] = ["t_s", "x_m", "y_m", "theta_rad"];
/// Measured and commanded wheel speeds [rad/s], the applied torque [N m].
pub const WHEEL_COLUMNS: [&str; 6] = [
    "w_r_rad_s",
    "w_l_rad_s",
    "w_ref_r_rad_s",
    "w_ref_l_rad_s",
    "tau_r_nm",
    "tau_l_nm",
];
/// The sliding variable s = w − w_d [rad/s].
pub const SLIDING_COLUMNS: [&str; 2] = ["s_r_rad_s", "s_l_rad_s"];
/// The observer's estimate d̂ [rad/s²].
pub const ESTIMATE_COLUMNS: [&str; 2] = ["d_hat_r_rad_s2", "d_hat_l_rad_s2"];

/// CSV header of [`Trace::write_csv`], in column order (units in the names).
pub const CSV_HEADER: [&str; 30] = join_columns(&[
    &POSE_COLUMNS,
    &["x_r_m", "y_r_m", "theta_r_rad"],
    &WHEEL_COLUMNS,
    &["tau_unsat_r_nm", "tau_unsat_l_nm"],
    &SLIDING_COLUMNS,
    &["d_r_rad_s2", "d_l_rad_s2"],
    &ESTIMATE_COLUMNS,
    &[
        "region",
        "e_x_m",
        "e_y_m",
        "e_theta_rad",
        "deviation_m",
        "sat_r",
        "sat_l",
        "k",
        "observer",
    ],
]);

/// The groups `parts` one after the other, as one header of `N` columns; a total other
/// than `N` does not compile (the constant's evaluation fails).
pub const fn join_columns<const N: usize>(parts: &[&[&'static str]]) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut k, mut i) = (0, 0);
    while i < parts.len() {
        let mut j = 0;
        while j < parts[i].len() {
            out[k] = parts[i][j];
            k += 1;
            j += 1;
        }
        i += 1;
    }
    assert!(
        k == N,
        "the column groups do not add up to the header's length"
    );
    out
}

/// Runs `$body` with `$c` bound to each column of `$trace` in turn: the one list of the
/// columns, for every operation that must reach all of them.
macro_rules! each_column {
    ($trace:expr, $c:ident => $body:expr) => {
        each_column!(@ $trace, $c, $body; t x y theta x_r y_r theta_r w w_true w_ref torque
            torque_unsat s d d_hat region e_x e_y e_theta deviation saturated)
    };
    (@ $trace:expr, $c:ident, $body:expr; $($column:ident)*) => {{
        let trace = &mut *$trace;
        $({
            let $c = &mut trace.$column;
            $body;
        })*
    }};
}

impl Trace {
    /// An empty trace for a run with control period `period_s` \[s\].
    ///
    /// `has_observer` says whether the controller estimates d̂ (SMC-NDO variants);
    /// metrics that need d̂ are only computed when it is set.
    pub fn new(period_s: f64, has_observer: bool) -> Result<Self, TraceError> {
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(TraceError::PeriodS(period_s));
        }
        Ok(Self {
            period_s,
            has_observer,
            ..Self::default()
        })
    }

    /// A trace for runs that are only scored (a tuning's evaluations): [`Trace::push`]
    /// fills only the columns [`Metrics::compute`](crate::verdict::metrics::Metrics::compute)
    /// reads, the same metrics with less memory written per period; the others (`x`,
    /// `y`, `theta`, `x_r`, `y_r`, `theta_r`, `w_ref`, `torque_unsat`, `region`) stay
    /// empty. [`Trace::reset`] keeps the choice.
    pub fn metrics_only() -> Self {
        Self {
            columns: Columns::Metrics,
            ..Self::default()
        }
    }

    /// Whether the trace holds every column (not one of [`Trace::metrics_only`]).
    pub fn has_all_columns(&self) -> bool {
        self.columns == Columns::All
    }

    /// Like [`Trace::new`], with room for `periods` rows reserved up front.
    pub fn with_capacity(
        period_s: f64,
        has_observer: bool,
        periods: usize,
    ) -> Result<Self, TraceError> {
        let mut trace = Self::new(period_s, has_observer)?;
        trace.reserve(periods);
        Ok(trace)
    }

    /// Reuses this trace's memory for a new run with period `period_s` \[s\]: every
    /// column emptied, its capacity kept, so a run of the same length allocates nothing
    /// (and touches no fresh pages).
    ///
    /// # Errors
    /// As [`Trace::new`]; the trace is unchanged then.
    pub fn reset(&mut self, period_s: f64, has_observer: bool) -> Result<(), TraceError> {
        let empty = Self::new(period_s, has_observer)?;
        // Every column, whichever this trace fills: one that fills fewer keeps none stale.
        each_column!(self, c => c.clear());
        self.period_s = empty.period_s;
        self.has_observer = empty.has_observer;
        self.rejected = empty.rejected;
        Ok(())
    }

    /// Room for `n` more rows in every column it fills.
    pub fn reserve(&mut self, n: usize) {
        match self.columns {
            Columns::All => each_column!(self, c => c.reserve(n)),
            Columns::Metrics => each_column!(@ self, c, c.reserve(n); t w w_true torque s d
                d_hat e_x e_y e_theta deviation saturated),
        }
    }

    /// Control period T_s \[s\].
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Whether the controller has a disturbance observer (d̂ is meaningful).
    pub fn has_observer(&self) -> bool {
        self.has_observer
    }

    /// Number of recorded periods.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when no period has been recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Appends period `k = self.len()`, at `t = k·T_s`.
    pub fn push(&mut self, row: &TraceRow) {
        let k = self.len();
        self.t.push(k as f64 * self.period_s);
        if self.columns == Columns::All {
            self.x.push(row.x);
            self.y.push(row.y);
            self.theta.push(row.theta);
            self.x_r.push(row.x_r);
            self.y_r.push(row.y_r);
            self.theta_r.push(row.theta_r);
            self.w_ref.push(row.w_ref);
            self.torque_unsat.push(row.torque_unsat);
            self.region.push(row.region);
        }
        self.w.push(row.w);
        self.w_true.push(row.w_true);
        self.torque.push(row.torque);
        self.s.push(row.s);
        self.d.push(row.d);
        self.d_hat.push(row.d_hat);
        self.e_x.push(row.e_x);
        self.e_y.push(row.e_y);
        self.e_theta.push(row.e_theta);
        self.deviation
            .push((row.x - row.x_r).hypot(row.y - row.y_r));
        self.saturated.push(row.saturated);
    }

    /// Writes the whole trace as CSV with the [`CSV_HEADER`] columns.
    ///
    /// Floats use Rust's shortest round-trip formatting, so reading the file back
    /// gives the same bits. `d_hat_*` fields are empty when the controller has no
    /// observer; `sat_*` and `observer` are `0`/`1`.
    ///
    /// # Errors
    /// Writing fails, or the trace is one of [`Trace::metrics_only`] (not every column).
    pub fn write_csv<W: Write>(&self, out: W) -> Result<(), csv::Error> {
        if !self.has_all_columns() {
            return Err(std::io::Error::other("a metrics-only trace has no pose columns").into());
        }
        let mut wtr = csv::Writer::from_writer(out);
        wtr.write_record(CSV_HEADER)?;
        let mut rec: Vec<String> = Vec::with_capacity(CSV_HEADER.len());
        let obs = if self.has_observer { "1" } else { "0" };
        for k in 0..self.len() {
            rec.clear();
            for v in [
                self.t[k],
                self.x[k],
                self.y[k],
                self.theta[k],
                self.x_r[k],
                self.y_r[k],
                self.theta_r[k],
            ] {
                rec.push(v.to_string());
            }
            for pair in [
                self.w[k],
                self.w_ref[k],
                self.torque[k],
                self.torque_unsat[k],
            ] {
                rec.extend(pair.iter().map(f64::to_string));
            }
            rec.extend(self.s[k].iter().map(f64::to_string));
            rec.extend(self.d[k].iter().map(f64::to_string));
            if self.has_observer {
                rec.extend(self.d_hat[k].iter().map(f64::to_string));
            } else {
                rec.extend([String::new(), String::new()]);
            }
            rec.push(self.region[k].to_string());
            for v in [self.e_x[k], self.e_y[k], self.e_theta[k], self.deviation[k]] {
                rec.push(v.to_string());
            }
            rec.extend(
                self.saturated[k]
                    .iter()
                    .map(|&b| if b { "1" } else { "0" }.to_string()),
            );
            rec.push(k.to_string());
            rec.push(obs.to_string());
            wtr.write_record(&rec)?;
        }
        wtr.flush()?;
        Ok(())
    }

    /// The CSV of [`Trace::write_csv`] as bytes (for [`crate::output::write_atomic`]).
    pub fn to_csv_bytes(&self) -> Result<Vec<u8>, csv::Error> {
        let mut buf = Vec::new();
        self.write_csv(&mut buf)?;
        Ok(buf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(k: usize) -> TraceRow {
        let f = k as f64;
        TraceRow {
            x: 3.0 + f,
            y: 2.0,
            x_r: f,
            y_r: 6.0,
            w: [0.1 * f, -0.1 * f],
            region: k % 3,
            saturated: [k == 1, false],
            ..TraceRow::default()
        }
    }

    #[test]
    fn rejects_bad_period() {
        assert_eq!(Trace::new(0.0, false), Err(TraceError::PeriodS(0.0)));
        assert!(Trace::new(f64::NAN, false).is_err());
        assert!(Trace::new(-1e-3, true).is_err());
        assert!(Trace::new(f64::INFINITY, true).is_err());
    }

    #[test]
    fn push_derives_time_and_deviation() {
        let mut tr = Trace::new(0.5, false).unwrap();
        for k in 0..3 {
            tr.push(&row(k));
        }
        assert_eq!(tr.len(), 3);
        assert_eq!(tr.t, vec![0.0, 0.5, 1.0]);
        // (3, 2) to (0, 6) is a 3-4-5 triangle.
        assert_eq!(tr.deviation, vec![5.0, 5.0, 5.0]);
        assert_eq!(tr.region, vec![0, 1, 2]);
    }

    #[test]
    fn a_metrics_only_trace_fills_the_metrics_columns_and_keeps_its_kind() {
        let mut full = Trace::new(0.5, true).unwrap();
        let mut lean = Trace::metrics_only();
        lean.reset(0.5, true).unwrap();
        lean.reserve(3);
        for k in 0..3 {
            full.push(&row(k));
            lean.push(&row(k));
        }
        assert!(full.has_all_columns() && !lean.has_all_columns());
        assert_eq!(
            (lean.t.clone(), lean.w.clone()),
            (full.t.clone(), full.w.clone())
        );
        assert_eq!(lean.deviation, full.deviation);
        assert_eq!(lean.saturated, full.saturated);
        assert!(lean.x.is_empty() && lean.region.is_empty() && lean.w_ref.is_empty());
        assert!(lean.to_csv_bytes().is_err(), "no pose columns to write");
        lean.reset(1e-3, false).unwrap();
        assert!(lean.is_empty() && !lean.has_all_columns());
    }

    #[test]
    fn csv_has_header_units_and_round_trips_values() {
        let mut tr = Trace::new(1e-3, false).unwrap();
        let mut r = row(1);
        r.theta = 0.1 + 0.2; // not exactly representable: checks round-trip formatting
        tr.push(&r);
        let text = String::from_utf8(tr.to_csv_bytes().unwrap()).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), CSV_HEADER.join(","));
        let fields: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(fields.len(), CSV_HEADER.len());
        let col = |name: &str| fields[CSV_HEADER.iter().position(|h| *h == name).unwrap()];
        assert_eq!(col("theta_rad").parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(col("w_r_rad_s"), "0.1");
        assert_eq!(col("d_hat_r_rad_s2"), "", "no observer: d_hat left empty");
        assert_eq!(col("sat_r"), "1");
        assert_eq!(col("sat_l"), "0");
        assert_eq!(col("region"), "1");
        assert_eq!(col("deviation_m"), "5");
        assert!(lines.next().is_none());
    }

    #[test]
    fn csv_writes_d_hat_with_observer() {
        let mut tr = Trace::new(1e-3, true).unwrap();
        tr.push(&TraceRow {
            d_hat: [1.5, -2.0],
            ..TraceRow::default()
        });
        let text = String::from_utf8(tr.to_csv_bytes().unwrap()).unwrap();
        let data = text.lines().nth(1).unwrap();
        let fields: Vec<&str> = data.split(',').collect();
        assert_eq!(fields[19], "1.5");
        assert_eq!(fields[20], "-2");
        assert_eq!(fields[29], "1");
    }
}
