//! Time along a path of length L under a speed limit per arc length and an acceleration
//! limit, starting and ending at rest: the fastest profile (forward and backward pass).

/// Arc length s on a grid with the speed at each point; constant acceleration between
/// two points, so s(t), ṡ and s̈ are exact for the profile.
#[derive(Debug, Clone)]
pub struct Profile {
    s: Vec<f64>,
    v: Vec<f64>,
    t: Vec<f64>,
}

impl Profile {
    /// The profile on the grid `s` (increasing, from 0) under `limit[i]` \[m/s\] at each
    /// point and `accel` \[m/s²\], with v = 0 at both ends.
    pub fn new(s: Vec<f64>, limit: &[f64], accel: f64) -> Self {
        let n = s.len();
        let mut v: Vec<f64> = limit.to_vec();
        v[0] = 0.0;
        v[n - 1] = 0.0;
        for i in 1..n {
            let reach = libm::sqrt(v[i - 1] * v[i - 1] + 2.0 * accel * (s[i] - s[i - 1]));
            v[i] = v[i].min(reach);
        }
        for i in (0..n - 1).rev() {
            let reach = libm::sqrt(v[i + 1] * v[i + 1] + 2.0 * accel * (s[i + 1] - s[i]));
            v[i] = v[i].min(reach);
        }
        let mut t = vec![0.0; n];
        for i in 1..n {
            let mean = v[i - 1] + v[i];
            t[i] = t[i - 1]
                + if mean > 0.0 {
                    2.0 * (s[i] - s[i - 1]) / mean
                } else {
                    0.0
                };
        }
        Self { s, v, t }
    }

    /// The time to the end \[s\].
    pub fn duration_s(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// (s \[m\], ṡ \[m/s\], s̈ \[m/s²\]) at time `t` \[s\]; at rest before 0 and after the end.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        if t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t >= self.t[n - 1] {
            return (self.s[n - 1], 0.0, 0.0);
        }
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n - 1) - 1;
        let ds = self.s[i + 1] - self.s[i];
        let a = (self.v[i + 1] * self.v[i + 1] - self.v[i] * self.v[i]) / (2.0 * ds);
        let tau = t - self.t[i];
        (
            self.s[i] + self.v[i] * tau + 0.5 * a * tau * tau,
            self.v[i] + a * tau,
            a,
        )
    }
}
