//! A course of straight lines and arcs, continuous in pose, driven at a cruise speed
//! with an acceleration limit from rest to rest.

use super::profile::Profile;
use crate::scenario::{ReferencePoint, ReferenceSection};

/// One piece, from where the one before it ends.
#[derive(Debug, Clone, Copy)]
struct Piece {
    /// Arc length at its start \[m\].
    s0: f64,
    /// Its length \[m\].
    length: f64,
    /// Curvature \[1/m\] (0: a line; positive: to the left).
    kappa: f64,
    /// The pose at its start (x, y \[m\], θ \[rad\]).
    start: [f64; 3],
}

impl Piece {
    /// Pose at `u` \[m\] into the piece.
    fn pose(&self, u: f64) -> [f64; 3] {
        let [x, y, th] = self.start;
        if self.kappa == 0.0 {
            return [x + u * libm::cos(th), y + u * libm::sin(th), th];
        }
        let th1 = th + self.kappa * u;
        [
            x + (libm::sin(th1) - libm::sin(th)) / self.kappa,
            y - (libm::cos(th1) - libm::cos(th)) / self.kappa,
            th1,
        ]
    }
}

/// The course and its time profile.
#[derive(Debug, Clone)]
pub struct Course {
    pieces: Vec<Piece>,
    profile: Profile,
}

/// Grid step of the time profile \[m\].
const STEP_M: f64 = 0.005;

impl Course {
    /// The course of a validated `kind = "segments"` section.
    pub fn new(section: &ReferenceSection) -> Self {
        let mut pieces = Vec::new();
        let mut pose = section.start;
        let mut s0 = 0.0;
        for seg in &section.segments {
            let (length, kappa) = match (seg.line, seg.radius, seg.angle) {
                (Some(l), _, _) => (l, 0.0),
                (None, Some(r), Some(a)) => (r * a.abs(), a.signum() / r),
                _ => continue, // not reached: validated
            };
            let piece = Piece {
                s0,
                length,
                kappa,
                start: pose,
            };
            pose = piece.pose(length);
            s0 += length;
            pieces.push(piece);
        }
        let n = ((s0 / STEP_M).ceil() as usize).max(2);
        let s: Vec<f64> = (0..=n).map(|i| s0 * i as f64 / n as f64).collect();
        let limit = vec![section.speed; s.len()];
        Self {
            pieces,
            profile: Profile::new(s, &limit, section.accel),
        }
    }

    /// The time to the end \[s\].
    pub fn duration_s(&self) -> f64 {
        self.profile.duration_s()
    }

    /// The reference at time `t` \[s\].
    pub fn at(&self, t: f64) -> ReferencePoint {
        let (s, v, a) = self.profile.at(t);
        let i = self
            .pieces
            .partition_point(|p| p.s0 <= s)
            .clamp(1, self.pieces.len())
            - 1;
        let p = &self.pieces[i];
        let [x, y, theta] = p.pose((s - p.s0).min(p.length));
        ReferencePoint {
            x,
            y,
            theta,
            v,
            omega: p.kappa * v,
            v_dot: a,
            omega_dot: p.kappa * a,
        }
    }
}
