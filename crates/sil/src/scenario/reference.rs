//! The reference trajectory a scenario asks the robot to follow (`[reference]`), as data
//! with its range checks; `sim::path` evaluates it.
//!
//! One flat table with a `kind` (default `"circle"`, so the reference scenario needs no
//! `kind`); each kind reads its own fields and rejects the others' (`docs/sil.md`).

use super::ScenarioError;
use serde::Deserialize;
use std::path::PathBuf;

/// Which path the reference follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum PathKind {
    /// x_r = c_x + R cos(Ω t), y_r = c_y + R sin(Ω t), θ_r = Ω t + sgn(Ω)·π/2.
    #[default]
    Circle,
    /// The lemniscate of Gerono at constant parameter rate: x_r = c_x + a sin(Ω t),
    /// y_r = c_y + a sin(Ω t) cos(Ω t).
    Lemniscate,
    /// Straight lines and arcs from `start`, driven at `speed` with `accel` limits,
    /// starting and ending at rest.
    Segments,
    /// A curve of continuous curvature through `points`, at most `speed`, `accel` and
    /// `lateral_accel`, starting and ending at rest.
    Waypoints,
    /// A timed table (`file`): t, x, y, theta, v, omega (v_dot, omega_dot optional).
    Csv,
}

/// One piece of a `segments` course: a straight line, or an arc.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// A straight line of this length \[m\], > 0.
    pub line: Option<f64>,
    /// An arc of this radius \[m\], > 0 (with `angle`).
    pub radius: Option<f64>,
    /// The arc's turning angle \[rad\], ≠ 0 (positive: to the left).
    pub angle: Option<f64>,
}

/// The `[reference]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReferenceSection {
    /// The path.
    pub kind: PathKind,
    /// Circle and lemniscate: centre (c_x, c_y) \[m\].
    pub center: [f64; 2],
    /// Circle: radius R \[m\], > 0.
    pub radius: f64,
    /// Circle: angular rate Ω \[rad/s\], ≠ 0 (positive: counter-clockwise).
    pub angular_rate: f64,
    /// Lemniscate: half-width a \[m\], > 0.
    pub size: f64,
    /// Lemniscate: parameter rate Ω \[rad/s\], ≠ 0 (one figure-eight every 2π/|Ω| s).
    pub rate: f64,
    /// Segments: the start pose (x \[m\], y \[m\], θ \[rad\]).
    pub start: [f64; 3],
    /// Segments, waypoints: cruise (or top) speed \[m/s\], > 0.
    pub speed: f64,
    /// Segments, waypoints: acceleration limit \[m/s²\], > 0.
    pub accel: f64,
    /// Waypoints: lateral acceleration limit v²κ \[m/s²\], > 0.
    pub lateral_accel: f64,
    /// Segments: the course, in order.
    pub segments: Vec<Segment>,
    /// Waypoints: the points to pass through, in order (at least 3) \[m\].
    pub points: Vec<[f64; 2]>,
    /// Csv: the table (relative paths are relative to the scenario file).
    pub file: Option<PathBuf>,
}

impl Default for ReferenceSection {
    /// Spec §4: the circle of radius 2 m about (2, 2) at 0.4 rad/s.
    fn default() -> Self {
        Self {
            kind: PathKind::Circle,
            center: [2.0, 2.0],
            radius: 2.0,
            angular_rate: 0.4,
            size: 2.0,
            rate: 0.2,
            start: [0.0, 0.0, 0.0],
            speed: 0.5,
            accel: 0.5,
            lateral_accel: 0.5,
            segments: Vec::new(),
            points: Vec::new(),
            file: None,
        }
    }
}

fn err(path: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::new(path, message)
}

fn finite(path: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(err(path, "must be a finite number"))
    }
}

fn positive(path: &str, v: f64) -> Result<(), ScenarioError> {
    finite(path, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(err(path, "must be > 0"))
    }
}

impl ReferenceSection {
    /// Checks the fields `kind` reads (the others keep their defaults and are ignored).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let p = |f: &str| format!("reference.{f}");
        match self.kind {
            PathKind::Circle => {
                finite(&p("center[0]"), self.center[0])?;
                finite(&p("center[1]"), self.center[1])?;
                positive(&p("radius"), self.radius)?;
                finite(&p("angular_rate"), self.angular_rate)?;
                if self.angular_rate == 0.0 {
                    return Err(err(p("angular_rate"), "must not be 0"));
                }
            }
            PathKind::Lemniscate => {
                finite(&p("center[0]"), self.center[0])?;
                finite(&p("center[1]"), self.center[1])?;
                positive(&p("size"), self.size)?;
                finite(&p("rate"), self.rate)?;
                if self.rate == 0.0 {
                    return Err(err(p("rate"), "must not be 0"));
                }
            }
            PathKind::Segments => {
                for (i, v) in self.start.iter().enumerate() {
                    finite(&p(&format!("start[{i}]")), *v)?;
                }
                positive(&p("speed"), self.speed)?;
                positive(&p("accel"), self.accel)?;
                if self.segments.is_empty() {
                    return Err(err(p("segments"), "must list at least one segment"));
                }
                for (i, s) in self.segments.iter().enumerate() {
                    let at = |f: &str| p(&format!("segments[{i}].{f}"));
                    match (s.line, s.radius, s.angle) {
                        (Some(l), None, None) => positive(&at("line"), l)?,
                        (None, Some(r), Some(a)) => {
                            positive(&at("radius"), r)?;
                            finite(&at("angle"), a)?;
                            if a == 0.0 {
                                return Err(err(at("angle"), "must not be 0"));
                            }
                        }
                        _ => {
                            return Err(err(
                                p(&format!("segments[{i}]")),
                                "is either { line = LENGTH } or { radius = R, angle = RAD }",
                            ));
                        }
                    }
                }
            }
            PathKind::Waypoints => {
                positive(&p("speed"), self.speed)?;
                positive(&p("accel"), self.accel)?;
                positive(&p("lateral_accel"), self.lateral_accel)?;
                if self.points.len() < 3 {
                    return Err(err(
                        p("points"),
                        "must list at least 3 points (a straight line between two: kind = \"segments\" with segments = [{ line = LENGTH }])",
                    ));
                }
                for (i, q) in self.points.iter().enumerate() {
                    finite(&p(&format!("points[{i}][0]")), q[0])?;
                    finite(&p(&format!("points[{i}][1]")), q[1])?;
                    if i > 0 && q == &self.points[i - 1] {
                        return Err(err(
                            p(&format!("points[{i}]")),
                            "repeats the point before it",
                        ));
                    }
                }
            }
            PathKind::Csv => {
                if self.file.is_none() {
                    return Err(err(p("file"), "kind = \"csv\" needs a file"));
                }
            }
        }
        Ok(())
    }
}

/// The reference at one instant, in `f64` (the loop converts it to `f32` for the controller).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferencePoint {
    /// x_r \[m\].
    pub x: f64,
    /// y_r \[m\].
    pub y: f64,
    /// θ_r \[rad\], continuous (not wrapped).
    pub theta: f64,
    /// v_r \[m/s\].
    pub v: f64,
    /// ω_r \[rad/s\].
    pub omega: f64,
    /// v̇_r \[m/s²\].
    pub v_dot: f64,
    /// ω̇_r \[rad/s²\].
    pub omega_dot: f64,
}
