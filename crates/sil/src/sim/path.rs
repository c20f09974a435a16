//! Reference trajectories: at time t, the pose (x_r, y_r, θ_r), v_r, ω_r and their time
//! derivatives v̇_r, ω̇_r, analytic wherever the path is (`docs/sil.md`, *Reference paths*).
//!
//! Every kind is built once from its `[reference]` table ([`Trajectory::new`]); `at` never
//! fails. Before the start (t < 0) and after the end of a finite path the reference rests
//! at the end pose.

mod as_f32;
mod course;
mod lemniscate;
mod profile;
mod spline;
mod table;
mod unwrap;

pub use as_f32::{f32_of, heading_f32, reference_state};

use crate::scenario::{PathKind, ReferencePoint, ReferenceSection, ScenarioError};
use ndo_smc::ReferenceState;
use std::f64::consts::FRAC_PI_2;
use std::path::Path;
use std::sync::Arc;

/// The circle of spec §4, started at angle 0 on the circle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Circle {
    center: [f64; 2],
    radius: f64,
    rate: f64,
}

impl Circle {
    /// libm trig: the same bits on every machine.
    fn at(&self, t: f64) -> ReferencePoint {
        let phase = self.rate * t;
        let heading_offset = if self.rate >= 0.0 {
            FRAC_PI_2
        } else {
            -FRAC_PI_2
        };
        ReferencePoint {
            x: self.center[0] + self.radius * libm::cos(phase),
            y: self.center[1] + self.radius * libm::sin(phase),
            theta: phase + heading_offset,
            v: self.radius * self.rate.abs(),
            omega: self.rate,
            v_dot: 0.0,
            omega_dot: 0.0,
        }
    }
}

// Built once per plan and shared behind an `Arc`: the size of a variant costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Kind {
    Circle(Circle),
    Lemniscate(lemniscate::Lemniscate),
    Course(course::Course),
    Spline(spline::Spline),
    Table(table::Table),
    Sampled(Sampled),
}

/// A path's points at t = k·T_s, k = 0, 1, …, computed once: a run reads them instead of
/// evaluating the path (and its trigonometry) every period.
struct Sampled {
    path: Trajectory,
    period_s: f64,
    /// Point k and the same point as the controller sees it ([`reference_state`]).
    points: Vec<(ReferencePoint, ReferenceState)>,
}

impl std::fmt::Debug for Sampled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sampled")
            .field("path", &self.path)
            .field("period_s", &self.period_s)
            .field("points", &self.points.len())
            .finish()
    }
}

impl Sampled {
    /// The stored point when `t` is exactly k·T_s of a stored k (the same bits the
    /// path gives there, as it was computed at that very t), else the path's own.
    fn at(&self, t: f64) -> ReferencePoint {
        let k = libm::round(t / self.period_s);
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // checked below
        let stored = (k >= 0.0)
            .then_some(k as usize)
            .filter(|&i| (i as f64 * self.period_s).to_bits() == t.to_bits())
            .and_then(|i| self.points.get(i));
        match stored {
            Some(&(p, _)) => p,
            None => self.path.at(t),
        }
    }
}

/// A built reference path; cheap to clone (shared).
#[derive(Clone)]
pub struct Trajectory(Arc<Kind>);

impl std::fmt::Debug for Trajectory {
    /// The path as built; a sampled path prints as the path it samples (the samples are
    /// a cache, not a different path: fingerprints stay the same).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &*self.0 {
            Kind::Sampled(s) => s.path.fmt(f),
            kind => f.debug_tuple("Trajectory").field(kind).finish(),
        }
    }
}

impl PartialEq for Trajectory {
    /// The same built path (clones of one another).
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Trajectory {
    /// Builds the path of `section`; a `csv` file is read relative to `base_dir`.
    ///
    /// # Errors
    /// A field the path cannot be built from, named by its path (`reference.file`,
    /// `reference.points[3]`, …), e.g. an unreadable table or a non-increasing time.
    pub fn new(section: &ReferenceSection, base_dir: Option<&Path>) -> Result<Self, ScenarioError> {
        section.validate()?;
        let kind = match section.kind {
            PathKind::Circle => Kind::Circle(Circle {
                center: section.center,
                radius: section.radius,
                rate: section.angular_rate,
            }),
            PathKind::Lemniscate => Kind::Lemniscate(lemniscate::Lemniscate::new(
                section.center,
                section.size,
                section.rate,
            )),
            PathKind::Segments => Kind::Course(course::Course::new(section)),
            PathKind::Waypoints => Kind::Spline(spline::Spline::new(section)?),
            PathKind::Csv => Kind::Table(table::Table::read(section, base_dir)?),
        };
        Ok(Self(Arc::new(kind)))
    }

    /// The circle of spec §4 (the reference scenario's path).
    pub fn paper_circle() -> Self {
        Self(Arc::new(Kind::Circle(Circle {
            center: [2.0, 2.0],
            radius: 2.0,
            rate: 0.4,
        })))
    }

    /// The reference at time `t` \[s\].
    pub fn at(&self, t: f64) -> ReferencePoint {
        match &*self.0 {
            Kind::Circle(c) => c.at(t),
            Kind::Lemniscate(l) => l.at(t),
            Kind::Course(c) => c.at(t),
            Kind::Spline(s) => s.at(t),
            Kind::Table(s) => s.at(t),
            Kind::Sampled(s) => s.at(t),
        }
    }

    /// The reference at t = k·`period_s` \[s\] and the same point as the controller sees
    /// it ([`reference_state`]): the bits of `at(k·period_s)`, read from memory without a
    /// search when the path was sampled at this very period and holds sample k.
    pub fn at_period(&self, k: usize, period_s: f64) -> (ReferencePoint, ReferenceState) {
        if let Kind::Sampled(s) = &*self.0
            && s.period_s.to_bits() == period_s.to_bits()
            && let Some(stored) = s.points.get(k)
        {
            return *stored;
        }
        let p = self.at(k as f64 * period_s);
        (p, reference_state(&p))
    }

    /// This path with its points at t = k·`period_s` \[s\], k < `steps`, computed now:
    /// the same points at every t, read from memory at those (for paths run many times,
    /// as a tuning ensemble's).
    pub fn sampled(&self, period_s: f64, steps: usize) -> Self {
        let path = match &*self.0 {
            Kind::Sampled(s) => s.path.clone(),
            _ => self.clone(),
        };
        let points = (0..steps)
            .map(|k| {
                let p = path.at(k as f64 * period_s);
                (p, reference_state(&p))
            })
            .collect();
        Self(Arc::new(Kind::Sampled(Sampled {
            path,
            period_s,
            points,
        })))
    }

    /// How long the path takes \[s\]; `None` for a closed path that repeats forever.
    pub fn duration_s(&self) -> Option<f64> {
        match &*self.0 {
            Kind::Circle(_) | Kind::Lemniscate(_) => None,
            Kind::Course(c) => Some(c.duration_s()),
            Kind::Spline(s) => Some(s.duration_s()),
            Kind::Table(s) => Some(s.duration_s()),
            Kind::Sampled(s) => s.path.duration_s(),
        }
    }
}

#[cfg(test)]
mod tests;
