//! The replay file header: which law runs, in which number type, what the probe
//! window measures, and every parameter the law is built from, so that the image
//! builds exactly the configuration the host builds (same `f32` inputs, same
//! builder code).
//!
//! Layout: [`HEADER_WORDS`] little-endian 32-bit words, `f32` fields as their IEEE
//! bits, enumerations as small integers (see the `W_*` word indices and
//! `docs/firmware.md`).

use crate::wire;
use ndo_smc::{
    DEFAULT_TIMER_HZ, Discretisation, EstimatorKind, EstimatorParams, KanayamaGains, ObserverGains,
    PiGains, RobotParams, SmcGains, SwitchingLaw, Wheels,
};

/// `"NDOP"` read as a little-endian word: marks a replay file.
pub const MAGIC: u32 = u32::from_le_bytes(*b"NDOP");
/// Format version; bumped whenever the header or a record changes shape (2: the
/// speed estimator and the encoder counts).
pub const VERSION: u32 = 2;
/// Header size in 32-bit words.
pub const HEADER_WORDS: usize = 30;
/// Header size in bytes.
pub const HEADER_BYTES: usize = 4 * HEADER_WORDS;

/// The velocity law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocityKind {
    /// PI per wheel (`pid`, `pid_fwd`), gains [`Header::pi`].
    Pi = 0,
    /// Sliding mode without observer (`smc`), gains [`Header::smc`].
    Smc = 1,
    /// Sliding mode with the disturbance observer (`smc_ndo`, `smc_ndo_fixed`).
    SmcNdo = 2,
}

/// The number type of the velocity law (the outer loop is always `f32`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarKind {
    /// IEEE binary32.
    F32 = 0,
    /// Signed Q16.16 (`ndo_smc::I16F16`).
    I16F16 = 1,
}

/// What the image brackets with the instruction-count markers on every step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Probe {
    /// Outer loop + velocity law (with the `f32` → scalar conversion between them).
    Step = 0,
    /// The velocity law's `step` call alone (inputs already converted).
    Velocity = 1,
    /// The outer loop's `step` call alone.
    Outer = 2,
}

/// Everything the image needs to build the law. Units as in `ndo-smc`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Header {
    /// The velocity law.
    pub velocity: VelocityKind,
    /// Its number type.
    pub scalar: ScalarKind,
    /// The measured part of the step.
    pub probe: Probe,
    /// The controller's nominal robot.
    pub robot: RobotParams,
    /// Kanayama gains.
    pub outer: KanayamaGains,
    /// Sliding-mode gains (ignored by PI).
    pub smc: SmcGains,
    /// Observer gains (used by SMC-NDO only).
    pub observer: ObserverGains,
    /// PI gains (used by PI only).
    pub pi: PiGains,
    /// Control period T_s \[s\].
    pub period_s: f32,
    /// The speed estimator the law reads from the input's encoder counts; `None`: the
    /// law reads the input's wheel speeds.
    pub estimator: Option<EstimatorParams>,
}

/// Why a header was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeaderError {
    /// Fewer than [`HEADER_BYTES`] bytes.
    Short,
    /// The first word is not [`MAGIC`]: not a replay file.
    Magic,
    /// A format version this build does not read.
    Version,
    /// An enumeration word out of range; names the field.
    Field(&'static str),
}

impl HeaderError {
    /// A short description for the console.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Short => "header: file shorter than the header",
            Self::Magic => "header: not a replay file (bad magic)",
            Self::Version => "header: unsupported format version",
            Self::Field(name) => name,
        }
    }
}

// Word indices.
const W_MAGIC: usize = 0;
const W_VERSION: usize = 1;
const W_VELOCITY: usize = 2;
const W_SCALAR: usize = 3;
const W_PROBE: usize = 4;
const W_ROBOT: usize = 5; // 10 words
const W_OUTER: usize = 15; // 3 words
const W_SMC: usize = 18; // λ, K, Φ
const W_SWITCHING: usize = 21;
const W_OBSERVER_GAIN: usize = 22;
const W_DISCRETISATION: usize = 23;
const W_PI: usize = 24; // k_p, k_i
const W_PERIOD: usize = 26;
const W_ESTIMATOR: usize = 27; // 0 none, 1 difference, 2 pll, 3 observer
const W_ESTIMATOR_BANDWIDTH: usize = 28;
const W_COUNTS_PER_REV: usize = 29;

impl Header {
    /// Encodes the header.
    pub fn to_bytes(&self) -> [u8; HEADER_BYTES] {
        let mut w = [0u32; HEADER_WORDS];
        let r = &self.robot;
        let floats: [(usize, &[f32]); 7] = [
            (
                W_ROBOT,
                &[
                    r.mass,
                    r.yaw_inertia,
                    r.wheel_radius,
                    r.track_width,
                    r.wheel_inertia,
                    r.viscous_friction,
                    r.torque_min.right,
                    r.torque_min.left,
                    r.torque_max.right,
                    r.torque_max.left,
                ],
            ),
            (W_OUTER, &[self.outer.kx, self.outer.ky, self.outer.ktheta]),
            (
                W_SMC,
                &[
                    self.smc.lambda,
                    self.smc.switching_gain,
                    self.smc.boundary_layer,
                ],
            ),
            (W_OBSERVER_GAIN, &[self.observer.gain]),
            (W_PI, &[self.pi.kp, self.pi.ki]),
            (W_PERIOD, &[self.period_s]),
            (
                W_ESTIMATOR_BANDWIDTH,
                &[self.estimator.map_or(0.0, |e| e.bandwidth)],
            ),
        ];
        for (start, values) in floats {
            for (slot, v) in w.iter_mut().skip(start).zip(values) {
                *slot = v.to_bits();
            }
        }
        let ints = [
            (W_MAGIC, MAGIC),
            (W_VERSION, VERSION),
            (W_VELOCITY, self.velocity as u32),
            (W_SCALAR, self.scalar as u32),
            (W_PROBE, self.probe as u32),
            (
                W_SWITCHING,
                match self.smc.law {
                    SwitchingLaw::BoundaryLayer => 0,
                    SwitchingLaw::Sign => 1,
                },
            ),
            (
                W_DISCRETISATION,
                match self.observer.discretisation {
                    Discretisation::Exact => 0,
                    Discretisation::ForwardEuler => 1,
                },
            ),
            (
                W_ESTIMATOR,
                match self.estimator.map(|e| e.kind) {
                    None => 0,
                    Some(EstimatorKind::Difference) => 1,
                    Some(EstimatorKind::Pll) => 2,
                    Some(EstimatorKind::Observer) => 3,
                    // Not carried: the records hold no edge times (refused on reading).
                    Some(EstimatorKind::EdgeTiming) => 4,
                },
            ),
            (
                W_COUNTS_PER_REV,
                self.estimator.map_or(0, |e| e.counts_per_rev),
            ),
        ];
        for (i, v) in ints {
            if let Some(slot) = w.get_mut(i) {
                *slot = v;
            }
        }
        wire::bytes(&w)
    }

    /// Decodes a header from the first [`HEADER_BYTES`] of `bytes`. Values are not
    /// validated here: the core's builders do that and name the offending field.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, HeaderError> {
        if bytes.len() < HEADER_BYTES {
            return Err(HeaderError::Short);
        }
        let w: [u32; HEADER_WORDS] = wire::words(bytes);
        let word = |i: usize| w.get(i).copied().unwrap_or_default();
        let f = |i: usize| f32::from_bits(word(i));
        if word(W_MAGIC) != MAGIC {
            return Err(HeaderError::Magic);
        }
        if word(W_VERSION) != VERSION {
            return Err(HeaderError::Version);
        }
        let velocity = match word(W_VELOCITY) {
            0 => VelocityKind::Pi,
            1 => VelocityKind::Smc,
            2 => VelocityKind::SmcNdo,
            _ => return Err(HeaderError::Field("header: velocity law out of range")),
        };
        let scalar = match word(W_SCALAR) {
            0 => ScalarKind::F32,
            1 => ScalarKind::I16F16,
            _ => return Err(HeaderError::Field("header: scalar kind out of range")),
        };
        let probe = match word(W_PROBE) {
            0 => Probe::Step,
            1 => Probe::Velocity,
            2 => Probe::Outer,
            _ => return Err(HeaderError::Field("header: probe out of range")),
        };
        let law = match word(W_SWITCHING) {
            0 => SwitchingLaw::BoundaryLayer,
            1 => SwitchingLaw::Sign,
            _ => return Err(HeaderError::Field("header: smc.law out of range")),
        };
        let discretisation = match word(W_DISCRETISATION) {
            0 => Discretisation::Exact,
            1 => Discretisation::ForwardEuler,
            _ => {
                return Err(HeaderError::Field(
                    "header: observer.discretisation out of range",
                ));
            }
        };
        let kind = match word(W_ESTIMATOR) {
            0 => None,
            1 => Some(EstimatorKind::Difference),
            2 => Some(EstimatorKind::Pll),
            3 => Some(EstimatorKind::Observer),
            4 => {
                return Err(HeaderError::Field(
                    "header: edge-timing needs edge times, which the records do not carry",
                ));
            }
            _ => return Err(HeaderError::Field("header: estimator kind out of range")),
        };
        let estimator = kind.map(|kind| EstimatorParams {
            kind,
            bandwidth: f(W_ESTIMATOR_BANDWIDTH),
            counts_per_rev: word(W_COUNTS_PER_REV),
            timer_hz: DEFAULT_TIMER_HZ,
        });
        let r = W_ROBOT;
        Ok(Self {
            velocity,
            scalar,
            probe,
            robot: RobotParams {
                mass: f(r),
                yaw_inertia: f(r + 1),
                wheel_radius: f(r + 2),
                track_width: f(r + 3),
                wheel_inertia: f(r + 4),
                viscous_friction: f(r + 5),
                torque_min: Wheels::new(f(r + 6), f(r + 7)),
                torque_max: Wheels::new(f(r + 8), f(r + 9)),
            },
            outer: KanayamaGains {
                kx: f(W_OUTER),
                ky: f(W_OUTER + 1),
                ktheta: f(W_OUTER + 2),
            },
            smc: SmcGains {
                lambda: f(W_SMC),
                switching_gain: f(W_SMC + 1),
                boundary_layer: f(W_SMC + 2),
                law,
            },
            observer: ObserverGains {
                gain: f(W_OBSERVER_GAIN),
                discretisation,
            },
            pi: PiGains {
                kp: f(W_PI),
                ki: f(W_PI + 1),
            },
            period_s: f(W_PERIOD),
            estimator,
        })
    }
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)] // tests poke single bytes
mod tests {
    use super::*;

    fn sample() -> Header {
        Header {
            velocity: VelocityKind::SmcNdo,
            scalar: ScalarKind::I16F16,
            probe: Probe::Velocity,
            robot: RobotParams::paper_figures(),
            outer: KanayamaGains::paper(),
            smc: SmcGains {
                law: SwitchingLaw::Sign,
                ..SmcGains::paper()
            },
            observer: ObserverGains {
                gain: 50.0,
                discretisation: Discretisation::ForwardEuler,
            },
            pi: PiGains { kp: 1.5, ki: -0.0 },
            period_s: 1.0e-3,
            estimator: Some(EstimatorParams {
                kind: EstimatorKind::Pll,
                bandwidth: 96.0,
                counts_per_rev: 4096,
                timer_hz: DEFAULT_TIMER_HZ,
            }),
        }
    }

    #[test]
    fn round_trips_bit_exactly() {
        let h = sample();
        let back = Header::from_bytes(&h.to_bytes());
        assert_eq!(back, Ok(h));
        // -0.0 == 0.0 under PartialEq: check the sign bit survived separately.
        assert_eq!(back.map(|b| b.pi.ki.to_bits()), Ok(0x8000_0000));
    }

    #[test]
    fn layout_matches_the_documented_words() {
        let b = sample().to_bytes();
        // Word 0: "NDOP"; word 1: version 2; words 2..5: SmcNdo = 2, I16F16 = 1, Velocity = 1.
        assert_eq!(b.get(..4), Some(&b"NDOP"[..]));
        assert_eq!(b.get(4..8), Some(&[2, 0, 0, 0][..]));
        assert_eq!(
            b.get(8..20),
            Some(&[2, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0][..])
        );
        // Word 5: mass 15.0 = 0x4170_0000; word 26: period 1e-3 = 0x3A83_126F.
        assert_eq!(b.get(20..24), Some(&[0, 0, 0x70, 0x41][..]));
        assert_eq!(b.get(104..108), Some(&[0x6F, 0x12, 0x83, 0x3A][..]));
        // Word 21: sign law = 1; word 23: forward Euler = 1.
        assert_eq!(b.get(84..88), Some(&[1, 0, 0, 0][..]));
        assert_eq!(b.get(92..96), Some(&[1, 0, 0, 0][..]));
        // Word 27: PLL = 2; word 28: bandwidth 96.0 = 0x42C0_0000; word 29: 4096 counts.
        assert_eq!(b.get(108..112), Some(&[2, 0, 0, 0][..]));
        assert_eq!(b.get(112..116), Some(&[0, 0, 0xC0, 0x42][..]));
        assert_eq!(b.get(116..120), Some(&[0, 0x10, 0, 0][..]));
        assert_eq!(b.len(), 120);
        // Without an estimator the three words are zero and read back as `None`.
        let plain = Header {
            estimator: None,
            ..sample()
        };
        let b = plain.to_bytes();
        assert_eq!(b.get(108..120), Some(&[0; 12][..]));
        assert_eq!(Header::from_bytes(&b), Ok(plain));
    }

    #[test]
    fn bad_headers_are_named_errors() {
        let good = sample().to_bytes();
        assert_eq!(
            Header::from_bytes(good.get(..HEADER_BYTES - 1).unwrap_or_default()),
            Err(HeaderError::Short)
        );
        let mut b = good;
        b[0] ^= 1;
        assert_eq!(Header::from_bytes(&b), Err(HeaderError::Magic));
        let mut b = good;
        b[4] = 1;
        assert_eq!(Header::from_bytes(&b), Err(HeaderError::Version));
        for (byte, name) in [
            (8, "velocity"),
            (12, "scalar"),
            (16, "probe"),
            (84, "smc.law"),
            (92, "discretisation"),
            (108, "estimator"),
        ] {
            let mut b = good;
            b[byte] = 7;
            let e = Header::from_bytes(&b).err().map(HeaderError::as_str);
            assert!(e.is_some_and(|e| e.contains(name)), "{name}: {e:?}");
        }
    }
}
