//! A curve of continuous curvature through waypoints (a natural cubic spline in x and y
//! over the chord length), time-parameterised under a top speed, an acceleration limit
//! and a lateral-acceleration limit, from rest to rest.

use super::profile::Profile;
use super::unwrap::Unwrap;
use crate::scenario::{ReferencePoint, ReferenceSection, ScenarioError};

/// Sub-steps per spline piece for the arc length and the time profile.
const STEPS_PER_PIECE: usize = 64;

/// One piece of a [`Cubic`] at a point: the values both evaluations start from.
struct Piece {
    /// y at the piece's first knot.
    y0: f64,
    /// Knot spacing.
    h: f64,
    /// Position within the piece, in [0, h].
    tau: f64,
    /// Second derivative at the piece's first knot.
    m0: f64,
    /// Second derivative at its second knot.
    m1: f64,
    /// First derivative at the piece's first knot.
    b: f64,
}

/// A natural cubic spline y(u) through (u_i, y_i): second derivatives m_i, m_0 = m_n = 0.
#[derive(Debug, Clone)]
struct Cubic {
    u: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
}

impl Cubic {
    /// Solves the tridiagonal system for the second derivatives (Thomas algorithm).
    fn new(u: &[f64], y: &[f64]) -> Self {
        let n = u.len() - 1;
        let h: Vec<f64> = (0..n).map(|i| u[i + 1] - u[i]).collect();
        let mut m = vec![0.0; n + 1];
        if n >= 2 {
            let k = n - 1; // unknowns m_1 … m_{n−1}
            let mut diag = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                diag[j] = 2.0 * (h[i - 1] + h[i]);
                rhs[j] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
            }
            for j in 1..k {
                let w = h[j] / diag[j - 1];
                diag[j] -= w * h[j];
                rhs[j] -= w * rhs[j - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for j in (0..k - 1).rev() {
                m[j + 1] = (rhs[j] - h[j + 1] * m[j + 2]) / diag[j];
            }
        }
        Self {
            u: u.to_vec(),
            y: y.to_vec(),
            m,
        }
    }

    /// The cubic piece `u` falls in (clamped to the knots' range), `u` within it.
    fn piece(&self, u: f64) -> Piece {
        let n = self.u.len() - 1;
        let i = self.u.partition_point(|&k| k <= u).clamp(1, n) - 1;
        let h = self.u[i + 1] - self.u[i];
        let tau = (u - self.u[i]).clamp(0.0, h);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let b = (self.y[i + 1] - self.y[i]) / h - h * (2.0 * m0 + m1) / 6.0;
        Piece {
            y0: self.y[i],
            h,
            tau,
            m0,
            m1,
            b,
        }
    }

    /// (y', y'', y''') at `u` (clamped to the knots' range).
    fn derivatives(&self, u: f64) -> [f64; 3] {
        let Piece {
            h, tau, m0, m1, b, ..
        } = self.piece(u);
        [
            b + m0 * tau + (m1 - m0) / (2.0 * h) * tau * tau,
            m0 + (m1 - m0) / h * tau,
            (m1 - m0) / h,
        ]
    }

    /// y(u).
    fn value(&self, u: f64) -> f64 {
        let Piece {
            y0,
            h,
            tau,
            m0,
            m1,
            b,
        } = self.piece(u);
        y0 + b * tau + m0 / 2.0 * tau * tau + (m1 - m0) / (6.0 * h) * tau * tau * tau
    }
}

/// The curve, its arc length on a grid, its heading and its time profile.
#[derive(Debug, Clone)]
pub struct Spline {
    x: Cubic,
    y: Cubic,
    /// Grid of the parameter and the arc length at each grid point.
    grid_u: Vec<f64>,
    grid_s: Vec<f64>,
    heading: Unwrap,
    profile: Profile,
}

impl Spline {
    /// The curve of a validated `kind = "waypoints"` section.
    ///
    /// # Errors
    /// A curve whose speed limit is zero somewhere (a cusp), named at `reference.points`.
    pub fn new(section: &ReferenceSection) -> Result<Self, ScenarioError> {
        let pts = &section.points;
        let mut u = vec![0.0];
        for w in pts.windows(2) {
            let d = libm::hypot(w[1][0] - w[0][0], w[1][1] - w[0][1]);
            u.push(u[u.len() - 1] + d);
        }
        let x = Cubic::new(&u, &pts.iter().map(|p| p[0]).collect::<Vec<_>>());
        let y = Cubic::new(&u, &pts.iter().map(|p| p[1]).collect::<Vec<_>>());
        let mut curve = Self {
            x,
            y,
            grid_u: Vec::new(),
            grid_s: Vec::new(),
            heading: Unwrap::sample(0.0, 1.0, 1, |_| 0.0),
            profile: Profile::new(vec![0.0, 1.0], &[0.0, 0.0], 1.0),
        };
        let n = (pts.len() - 1) * STEPS_PER_PIECE;
        let end = u[u.len() - 1];
        let grid_u: Vec<f64> = (0..=n).map(|i| end * i as f64 / n as f64).collect();
        let mut grid_s = vec![0.0];
        for w in grid_u.windows(2) {
            grid_s.push(grid_s[grid_s.len() - 1] + curve.length_between(w[0], w[1]));
        }
        let mut limit = Vec::with_capacity(grid_u.len());
        for &g in &grid_u {
            let (_, kappa, _) = curve.geometry(g);
            let lateral = if kappa.abs() > 0.0 {
                libm::sqrt(section.lateral_accel / kappa.abs())
            } else {
                f64::INFINITY
            };
            limit.push(section.speed.min(lateral));
        }
        if !grid_s.windows(2).all(|w| w[1] > w[0]) {
            return Err(ScenarioError::new(
                "reference.points",
                "the curve through these points has a cusp (zero length somewhere)",
            ));
        }
        curve.heading = Unwrap::sample(0.0, end, n * 4, |g| {
            let [dx, ..] = curve.x.derivatives(g);
            let [dy, ..] = curve.y.derivatives(g);
            libm::atan2(dy, dx)
        });
        curve.profile = Profile::new(grid_s.clone(), &limit, section.accel);
        curve.grid_u = grid_u;
        curve.grid_s = grid_s;
        Ok(curve)
    }

    /// |r'(u)|.
    fn speed_of(&self, u: f64) -> f64 {
        let [dx, ..] = self.x.derivatives(u);
        let [dy, ..] = self.y.derivatives(u);
        libm::hypot(dx, dy)
    }

    /// Arc length from `a` to `b` (3-point Gauss–Legendre: exact to ~10⁻¹² on a sub-step).
    fn length_between(&self, a: f64, b: f64) -> f64 {
        const X: f64 = 0.774_596_669_241_483_4; // √(3/5)
        let (mid, half) = ((a + b) / 2.0, (b - a) / 2.0);
        half * (5.0 / 9.0 * self.speed_of(mid - half * X)
            + 8.0 / 9.0 * self.speed_of(mid)
            + 5.0 / 9.0 * self.speed_of(mid + half * X))
    }

    /// (|r'|, κ, dκ/ds) at parameter `u`.
    fn geometry(&self, u: f64) -> (f64, f64, f64) {
        let [x1, x2, x3] = self.x.derivatives(u);
        let [y1, y2, y3] = self.y.derivatives(u);
        let q2 = x1 * x1 + y1 * y1;
        let q = libm::sqrt(q2);
        let cross = x1 * y2 - y1 * x2;
        let kappa = cross / (q2 * q);
        let dcross = x1 * y3 - y1 * x3;
        let dot = x1 * x2 + y1 * y2;
        let dkappa_du = (dcross * q2 - 3.0 * cross * dot) / (q2 * q2 * q);
        (q, kappa, dkappa_du / q)
    }

    /// The parameter at arc length `s` (grid, then Newton on the exact arc length).
    fn param_at(&self, s: f64) -> f64 {
        let n = self.grid_s.len() - 1;
        let j = self.grid_s.partition_point(|&g| g <= s).clamp(1, n) - 1;
        let (u0, s0) = (self.grid_u[j], self.grid_s[j]);
        let mut u = u0 + (s - s0) / self.speed_of(u0);
        for _ in 0..3 {
            u -= (s0 + self.length_between(u0, u) - s) / self.speed_of(u);
        }
        u.clamp(0.0, self.grid_u[n])
    }

    /// The time to the end \[s\].
    pub fn duration_s(&self) -> f64 {
        self.profile.duration_s()
    }

    /// The reference at time `t` \[s\].
    pub fn at(&self, t: f64) -> ReferencePoint {
        let (s, v, a) = self.profile.at(t);
        let u = self.param_at(s);
        let [dx, ..] = self.x.derivatives(u);
        let [dy, ..] = self.y.derivatives(u);
        let (_, kappa, dkappa_ds) = self.geometry(u);
        ReferencePoint {
            x: self.x.value(u),
            y: self.y.value(u),
            theta: self.heading.fix(u, libm::atan2(dy, dx)),
            v,
            omega: kappa * v,
            v_dot: a,
            omega_dot: dkappa_ds * v * v + kappa * a,
        }
    }
}
