//! The excitation profile: wheel-speed references that make a log identifiable.
//!
//! Like WPILib SysId's tests, in this order (times for the default 60 s; a longer or
//! shorter profile scales every part): slow triangular ramps (quasistatic) forward and
//! turning, speed steps (dynamic) forward and turning, a chirp on each wheel alone
//! (0.2 → 2 Hz, the other wheel held at 0), and a pseudo-random binary sequence on both
//! wheels (independent levels, random hold times), each part separated by a rest. Speeds
//! are fractions of `amplitude · max_wheel_speed`.
//!
//! The file is what `ndo-smc-ctl play` reads (crates/host, `profile.rs`): CSV
//! `t_s,w_r_rad_s,w_l_rad_s`, each row holding until the next.

use ndo_smc_plant::SplitMix64;
use std::f64::consts::TAU;
use std::io::Write;
use std::path::{Path, PathBuf};

/// CSV header of a profile.
pub const PROFILE_HEADER: [&str; 3] = ["t_s", "w_r_rad_s", "w_l_rad_s"];

/// Length of the profile the parts are laid out for \[s\].
const BASE_DURATION_S: f64 = 60.0;

/// How to generate a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExcitationConfig {
    /// The robot's wheel speed limit \[rad/s\].
    pub max_wheel_speed: f64,
    /// Largest reference as a fraction of `max_wheel_speed`, in (0, 1] \[-\].
    pub amplitude: f64,
    /// Total duration \[s\], ≥ 10.
    pub duration_s: f64,
    /// Interval between profile rows \[s\], in \[0.001, 0.1\].
    pub row_period_s: f64,
    /// Seed of the pseudo-random binary sequence.
    pub seed: u64,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        Self {
            max_wheel_speed: 16.0,
            amplitude: 0.6,
            duration_s: BASE_DURATION_S,
            row_period_s: 0.01,
            seed: 1,
        }
    }
}

/// Why a profile cannot be generated, read or written.
#[derive(Debug, thiserror::Error)]
pub enum ExciteError {
    /// A generation option is out of range.
    #[error("--{option}: {message}, got {value}")]
    Option {
        /// The option's name.
        option: &'static str,
        /// What it must be.
        message: &'static str,
        /// The value given.
        value: f64,
    },
    /// A profile file could not be read or written.
    #[error("{file}: {message}")]
    File {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl ExcitationConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`ExciteError::Option`] naming the option.
    pub fn validate(&self) -> Result<(), ExciteError> {
        let check = |ok: bool, option, message, value| {
            if ok {
                Ok(())
            } else {
                Err(ExciteError::Option {
                    option,
                    message,
                    value,
                })
            }
        };
        let w = self.max_wheel_speed;
        check(
            w.is_finite() && w > 0.0,
            "max-wheel-speed",
            "must be > 0 rad/s",
            w,
        )?;
        let a = self.amplitude;
        check(a > 0.0 && a <= 1.0, "amplitude", "must be in (0, 1]", a)?;
        let d = self.duration_s;
        check(d.is_finite() && d >= 10.0, "duration", "must be >= 10 s", d)?;
        let p = self.row_period_s;
        check(
            (0.001..=0.1).contains(&p),
            "row-period",
            "must be in [0.001, 0.1] s",
            p,
        )
    }
}

/// A wheel-speed profile: rows of (time, `[w_R, w_L]`), each holding until the next.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Profile {
    /// Row start times \[s\], strictly increasing from 0.
    pub t: Vec<f64>,
    /// Wheel-speed references \[rad/s\], `[R, L]`.
    pub w: Vec<[f64; 2]>,
}

/// One part of the profile: its length at the base duration \[s\] and its shape, a
/// function of the time into the part \[s, base\] giving `[R, L]` in units of the
/// amplitude.
struct Part {
    seconds: f64,
    shape: Box<dyn Fn(f64) -> [f64; 2]>,
}

/// Triangle 0 → 1 → 0 → −1 → 0 over `len`.
fn triangle(t: f64, len: f64) -> f64 {
    let x = 4.0 * t / len;
    match x {
        x if x < 1.0 => x,
        x if x < 3.0 => 2.0 - x,
        x => x - 4.0,
    }
}

/// Levels 0.7, 0, −0.7, 0 for a quarter of `len` each.
fn steps(t: f64, len: f64) -> f64 {
    match (4.0 * t / len).floor() as i64 {
        0 => 0.7,
        2 => -0.7,
        _ => 0.0,
    }
}

/// A linear chirp of amplitude 0.5 from 0.2 to 2 Hz over `len`, starting and ending at 0.
fn chirp(t: f64, len: f64) -> f64 {
    let (f0, f1) = (0.2, 2.0);
    let phase = TAU * (f0 * t + (f1 - f0) * t * t / (2.0 * len));
    0.5 * phase.sin() * (std::f64::consts::PI * t / len).sin().powi(2)
}

/// A pseudo-random binary sequence per wheel: levels ±0.5, held 0.2–0.6 s at random.
fn prbs(seed: u64, len: f64) -> impl Fn(f64) -> [f64; 2] {
    let mut rng = SplitMix64::new(seed);
    let mut switches: Vec<(f64, [f64; 2])> = Vec::new();
    let mut at = [0.0; 2];
    let mut level = [0.5, -0.5];
    let mut t = 0.0;
    while t < len {
        switches.push((t, level));
        let wheel = usize::from(at[1] < at[0]);
        let hold = 0.2 + 0.4 * rng.uniform();
        at[wheel] += hold;
        level[wheel] = -level[wheel];
        t = at[0].min(at[1]);
    }
    move |t: f64| {
        let i = switches.partition_point(|s| s.0 <= t).saturating_sub(1);
        switches.get(i).map_or([0.0; 2], |s| s.1)
    }
}

fn parts(seed: u64) -> Vec<Part> {
    let rest = || Part {
        seconds: 1.0,
        shape: Box::new(|_| [0.0; 2]),
    };
    let part = |seconds: f64, shape: Box<dyn Fn(f64) -> [f64; 2]>| Part { seconds, shape };
    vec![
        rest(),
        part(10.0, Box::new(|t| [triangle(t, 10.0); 2])),
        rest(),
        part(
            10.0,
            Box::new(|t| {
                let x = triangle(t, 10.0);
                [x, -x]
            }),
        ),
        rest(),
        part(6.0, Box::new(|t| [steps(t, 6.0); 2])),
        rest(),
        part(
            6.0,
            Box::new(|t| {
                let x = steps(t, 6.0);
                [x, -x]
            }),
        ),
        rest(),
        part(7.0, Box::new(|t| [chirp(t, 7.0), 0.0])),
        rest(),
        part(7.0, Box::new(|t| [0.0, chirp(t, 7.0)])),
        rest(),
        part(6.0, Box::new(prbs(seed, 6.0))),
        rest(),
    ]
}

impl Profile {
    /// The excitation of `config`.
    ///
    /// # Errors
    /// [`ExciteError::Option`] for an option out of range.
    pub fn excitation(config: &ExcitationConfig) -> Result<Self, ExciteError> {
        config.validate()?;
        let parts = parts(config.seed);
        let base: f64 = parts.iter().map(|p| p.seconds).sum();
        let stretch = config.duration_s / base;
        let peak = config.amplitude * config.max_wheel_speed;
        let mut profile = Self::default();
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // ≥ 100 rows
        let rows = (config.duration_s / config.row_period_s).round() as usize;
        let mut start = 0.0;
        let mut part = parts.iter();
        let mut current = part.next();
        for k in 0..rows {
            #[allow(clippy::cast_precision_loss)]
            let t = k as f64 * config.row_period_s;
            let tb = t / stretch;
            while let Some(p) = current
                && tb >= start + p.seconds
            {
                start += p.seconds;
                current = part.next();
            }
            let w = current.map_or([0.0; 2], |p| (p.shape)(tb - start));
            profile.t.push(t);
            profile.w.push(w.map(|x| x * peak));
        }
        // End at rest.
        profile.t.push(config.duration_s);
        profile.w.push([0.0; 2]);
        Ok(profile)
    }

    /// The last row's start time \[s\].
    pub fn duration_s(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// The reference at time `t` \[s\]: the last row with t_s ≤ t (0 before the first).
    pub fn at(&self, t: f64) -> [f64; 2] {
        let i = self.t.partition_point(|&s| s <= t);
        i.checked_sub(1).map_or([0.0; 2], |i| self.w[i])
    }

    /// Writes the profile as CSV.
    ///
    /// # Errors
    /// The writer's.
    pub fn write_csv<W: Write>(&self, out: W) -> Result<(), csv::Error> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record(PROFILE_HEADER)?;
        for (t, v) in self.t.iter().zip(&self.w) {
            w.write_record([
                format!("{t:.4}"),
                format!("{:.6}", v[0]),
                format!("{:.6}", v[1]),
            ])?;
        }
        w.flush()?;
        Ok(())
    }

    /// Reads a profile CSV (`t_s`, `w_r_rad_s`, `w_l_rad_s`; time increasing).
    ///
    /// # Errors
    /// [`ExciteError::File`] naming the line and column.
    pub fn read(file: &Path) -> Result<Self, ExciteError> {
        let err = |message: String| ExciteError::File {
            file: file.to_path_buf(),
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(file)
            .map_err(|e| err(e.to_string()))?;
        let header = reader.headers().map_err(|e| err(e.to_string()))?.clone();
        let mut cols = [0usize; 3];
        for (c, name) in cols.iter_mut().zip(PROFILE_HEADER) {
            *c = header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| err(format!("missing column `{name}`")))?;
        }
        let mut p = Self::default();
        for (i, record) in reader.records().enumerate() {
            let line = i + 2;
            let record = record.map_err(|e| err(format!("line {line}: {e}")))?;
            let mut v = [0.0; 3];
            for ((x, &c), name) in v.iter_mut().zip(&cols).zip(PROFILE_HEADER) {
                let text = record.get(c).unwrap_or("");
                *x = text
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        err(format!(
                            "line {line}, `{name}`: not a finite number: {text:?}"
                        ))
                    })?;
            }
            if let Some(&last) = p.t.last()
                && v[0] <= last
            {
                return Err(err(format!(
                    "line {line}, `t_s`: {} does not increase",
                    v[0]
                )));
            }
            p.t.push(v[0]);
            p.w.push([v[1], v[2]]);
        }
        if p.t.is_empty() {
            return Err(err("no rows".into()));
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests;
