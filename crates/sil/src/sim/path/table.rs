//! A timed reference table from a CSV file: t, x, y, theta, v, omega (v_dot and omega_dot
//! optional), interpolated linearly; missing accelerations by central differences.

use super::unwrap::nearest_branch;
use crate::scenario::{ReferencePoint, ReferenceSection, ScenarioError};
use std::path::Path;

/// Columns every table has, in any order.
const REQUIRED: [&str; 6] = ["t", "x", "y", "theta", "v", "omega"];

/// Largest accepted gap between a row's position and where the rows' speeds and headings
/// say it should be: this share of the distance driven, plus [`CONSISTENCY_ABS_M`].
const CONSISTENCY_REL: f64 = 0.1;
/// Its absolute part \[m\].
const CONSISTENCY_ABS_M: f64 = 0.01;

/// The rows: one `ReferencePoint` per time.
#[derive(Debug, Clone)]
pub struct Table {
    t: Vec<f64>,
    rows: Vec<ReferencePoint>,
}

fn err(message: String) -> ScenarioError {
    ScenarioError::new("reference.file", message)
}

impl Table {
    /// Reads the validated `kind = "csv"` section's file, relative to `base_dir`.
    ///
    /// # Errors
    /// `reference.file`: unreadable, a missing column, a value that is not a finite
    /// number, fewer than two rows, a time that does not increase, or a row that the
    /// speeds and headings before it do not reach (each named by its row and line).
    pub fn read(
        section: &ReferenceSection,
        base_dir: Option<&Path>,
    ) -> Result<Self, ScenarioError> {
        let Some(file) = &section.file else {
            return Err(err("kind = \"csv\" needs a file".into()));
        };
        let path = match base_dir {
            Some(d) if file.is_relative() => d.join(file),
            _ => file.clone(),
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(&path)
            .map_err(|e| err(format!("{}: {e}", path.display())))?;
        let headers = reader
            .headers()
            .map_err(|e| err(format!("{}: {e}", path.display())))?
            .clone();
        let column = |name: &str| headers.iter().position(|h| h == name);
        let mut index = [0usize; 6];
        for (slot, name) in index.iter_mut().zip(REQUIRED) {
            *slot = column(name).ok_or_else(|| {
                err(format!(
                    "{}: no column `{name}` (the header needs {})",
                    path.display(),
                    REQUIRED.join(", ")
                ))
            })?;
        }
        let (v_dot, omega_dot) = (column("v_dot"), column("omega_dot"));
        let mut t = Vec::new();
        let mut rows: Vec<ReferencePoint> = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let line = i + 2;
            let record = record.map_err(|e| err(format!("{} line {line}: {e}", path.display())))?;
            let get = |c: usize, name: &str| -> Result<f64, ScenarioError> {
                let text = record.get(c).unwrap_or("");
                text.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        err(format!(
                            "{} line {line}: `{name}` = `{text}` is not a finite number",
                            path.display()
                        ))
                    })
            };
            let ti = get(index[0], "t")?;
            if let Some(&prev) = t.last()
                && ti <= prev
            {
                return Err(err(format!(
                    "{} line {line}: t = {ti} s does not increase (the row before has {prev} s)",
                    path.display()
                )));
            }
            let mut p = ReferencePoint {
                x: get(index[1], "x")?,
                y: get(index[2], "y")?,
                theta: get(index[3], "theta")?,
                v: get(index[4], "v")?,
                omega: get(index[5], "omega")?,
                v_dot: f64::NAN,
                omega_dot: f64::NAN,
            };
            if let Some(c) = v_dot {
                p.v_dot = get(c, "v_dot")?;
            }
            if let Some(c) = omega_dot {
                p.omega_dot = get(c, "omega_dot")?;
            }
            if let Some(prev) = rows.last() {
                p.theta = nearest_branch(p.theta, prev.theta);
                check_consistent(prev, &p, ti - t[t.len() - 1])
                    .map_err(|m| err(format!("{} line {line}: {m}", path.display())))?;
            }
            t.push(ti);
            rows.push(p);
        }
        if rows.len() < 2 {
            return Err(err(format!("{}: needs at least two rows", path.display())));
        }
        let n = rows.len();
        for i in 0..n {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = t[b] - t[a];
            if rows[i].v_dot.is_nan() {
                rows[i].v_dot = (rows[b].v - rows[a].v) / dt;
            }
            if rows[i].omega_dot.is_nan() {
                rows[i].omega_dot = (rows[b].omega - rows[a].omega) / dt;
            }
        }
        Ok(Self { t, rows })
    }

    /// The time from the first row to the last \[s\].
    pub fn duration_s(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// The reference at time `t` \[s\]: the rows interpolated; before the first and after
    /// the last row, that row's pose at rest.
    pub fn at(&self, t: f64) -> ReferencePoint {
        let n = self.t.len();
        let rest = |p: ReferencePoint| ReferencePoint {
            v: 0.0,
            omega: 0.0,
            v_dot: 0.0,
            omega_dot: 0.0,
            ..p
        };
        if t < self.t[0] {
            return rest(self.rows[0]);
        }
        if t >= self.t[n - 1] {
            return rest(self.rows[n - 1]);
        }
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n - 1) - 1;
        let f = (t - self.t[i]) / (self.t[i + 1] - self.t[i]);
        let (a, b) = (&self.rows[i], &self.rows[i + 1]);
        let mix = |p: f64, q: f64| p + f * (q - p);
        ReferencePoint {
            x: mix(a.x, b.x),
            y: mix(a.y, b.y),
            theta: mix(a.theta, b.theta),
            v: mix(a.v, b.v),
            omega: mix(a.omega, b.omega),
            v_dot: mix(a.v_dot, b.v_dot),
            omega_dot: mix(a.omega_dot, b.omega_dot),
        }
    }
}

/// Whether row `b`, `dt` after row `a`, is where their speeds and headings lead.
fn check_consistent(a: &ReferencePoint, b: &ReferencePoint, dt: f64) -> Result<(), String> {
    let px = 0.5 * dt * (a.v * libm::cos(a.theta) + b.v * libm::cos(b.theta));
    let py = 0.5 * dt * (a.v * libm::sin(a.theta) + b.v * libm::sin(b.theta));
    let gap = libm::hypot(b.x - a.x - px, b.y - a.y - py);
    let allowed = CONSISTENCY_REL * libm::hypot(px, py) + CONSISTENCY_ABS_M;
    let heading_gap = (b.theta - a.theta - 0.5 * dt * (a.omega + b.omega)).abs();
    if gap > allowed {
        return Err(format!(
            "x, y moved {gap:.3} m away from where v and theta lead (allowed {allowed:.3} m): \
             kinematically inconsistent rows"
        ));
    }
    if heading_gap > CONSISTENCY_REL * (0.5 * dt * (a.omega + b.omega)).abs() + 0.05 {
        return Err(format!(
            "theta turned {heading_gap:.3} rad more than omega says: kinematically inconsistent rows"
        ));
    }
    Ok(())
}
