//! Replay records after the header: fixed-size, little-endian 32-bit words.
//!
//! An input file is a [`Header`](crate::Header) then a sequence of [`INPUT_BYTES`]-byte
//! [`Input`] records; the image writes one [`OUTPUT_BYTES`]-byte [`Output`] record per
//! input, in order, with no header. Little-endian on both sides (Cortex-M and
//! x86-64/aarch64 hosts all are, but the codec does not rely on it).

use crate::scalar::WireScalar;
use crate::wire;
use ndo_smc::{InputFault, Pose, PoseError, ReferenceState, StepRecord, WheelReference, Wheels};

/// Words in one input record.
pub const INPUT_WORDS: usize = 12;
/// Size of one input record in bytes.
pub const INPUT_BYTES: usize = 4 * INPUT_WORDS;
/// Words in one output record.
pub const OUTPUT_WORDS: usize = 20;
/// Size of one output record in bytes.
pub const OUTPUT_BYTES: usize = 4 * OUTPUT_WORDS;

/// What the controller reads at the start of one period (all `f32`, as the SIL
/// harness hands it to the law): the reference, the true pose, the measured wheel
/// speeds, the encoder counters. Words: x_r, y_r, θ_r, v_r, ω_r, x, y, θ, w_R, w_L
/// (`f32` bits), n_R, n_L (`u32`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Input {
    /// Reference pose (x_r \[m\], y_r \[m\], θ_r \[rad\]) and speeds (v_r \[m/s\], ω_r \[rad/s\]).
    pub reference: ReferenceState,
    /// True pose (x \[m\], y \[m\], θ \[rad\]).
    pub pose: Pose,
    /// Measured wheel speeds \[rad/s\] (what a law without an estimator reads).
    pub w: Wheels<f32>,
    /// The encoder counters (32-bit, wrapping; what a law with an estimator reads, zero
    /// without an encoder).
    pub counts: Wheels<u32>,
}

impl Input {
    /// The robot exactly on the paper's circle, wheels at the reference speeds: the
    /// self test's and the law tests' known point.
    ///
    /// paper-figures: r = 0.05 m, b = 0.05 m; v_r = 0.8 m/s, ω_r = 0.4 rad/s, so
    /// w_R = (v + ω·b/2)/r = (0.8 + 0.01)/0.05 = 16.2 rad/s, w_L = (0.8 − 0.01)/0.05 = 15.8.
    pub fn on_reference() -> Self {
        let pose = Pose {
            x: 4.0,
            y: 2.0,
            theta: core::f32::consts::FRAC_PI_2,
        };
        Self {
            reference: ReferenceState {
                pose,
                v: 0.8,
                omega: 0.4,
                v_dot: 0.0,
                omega_dot: 0.0,
            },
            pose,
            w: Wheels::new(16.2, 15.8),
            counts: Wheels::splat(0),
        }
    }

    /// Decodes a record.
    pub fn from_bytes(bytes: &[u8; INPUT_BYTES]) -> Self {
        let words = wire::words::<INPUT_WORDS>(bytes);
        let [xr, yr, thr, v, om, x, y, th, wr, wl, ..] = words.map(f32::from_bits);
        let [.., nr, nl] = words;
        Self {
            reference: ReferenceState {
                pose: Pose {
                    x: xr,
                    y: yr,
                    theta: thr,
                },
                v,
                omega: om,
                v_dot: 0.0,
                omega_dot: 0.0,
            },
            pose: Pose { x, y, theta: th },
            w: Wheels::new(wr, wl),
            counts: Wheels::new(nr, nl),
        }
    }

    /// Encodes the record.
    pub fn to_bytes(&self) -> [u8; INPUT_BYTES] {
        let r = &self.reference;
        let p = &self.pose;
        let f = [
            r.pose.x,
            r.pose.y,
            r.pose.theta,
            r.v,
            r.omega,
            p.x,
            p.y,
            p.theta,
            self.w.right,
            self.w.left,
        ]
        .map(f32::to_bits);
        let mut w = [0u32; INPUT_WORDS];
        for (slot, v) in w
            .iter_mut()
            .zip(f.into_iter().chain([self.counts.right, self.counts.left]))
        {
            *slot = v;
        }
        wire::bytes(&w)
    }
}

/// Names of the output words, in order, for mismatch reports (the first 17 are the
/// core's [`ndo_smc::CASCADE_SIGNALS`], as the SIL's replay files name them). Words 0–8 are the outer
/// loop's `f32` results; words 9–16 the velocity law's, as bits of its scalar
/// (`f32` bits, or the raw `i32` of Q16.16); word 17 the flags: saturation in bit 0
/// (right) and bit 1 (left), the velocity law's input-fault bits
/// (`ndo_smc::InputFault::bits`) in bits 8–15; words 18–19 the speed estimator's
/// wheel speeds ŵ \[rad/s\] in the law's scalar (zero without an estimator).
// Built in const evaluation, where an index out of range fails the build.
#[allow(clippy::indexing_slicing)]
pub const SIGNALS: [&str; OUTPUT_WORDS] = {
    let cascade = ndo_smc::CASCADE_SIGNALS;
    let mut names = [""; OUTPUT_WORDS];
    let mut i = 0;
    while i < cascade.len() {
        names[i] = cascade[i];
        i += 1;
    }
    names[cascade.len()] = "flags";
    names[cascade.len() + 1] = "w_hat_r";
    names[cascade.len() + 2] = "w_hat_l";
    names
};

/// Everything one step produced, as raw words (see [`SIGNALS`]), so that a comparison
/// is bit for bit whatever the scalar.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Output(pub [u32; OUTPUT_WORDS]);

impl Output {
    /// Packs the outer loop's and the velocity law's results, the law's input-fault
    /// bits after the step and the speed estimate `w_hat` the law read (if any).
    pub fn new<S: WireScalar>(
        wheel_ref: &WheelReference,
        record: &StepRecord<S>,
        fault: InputFault,
        w_hat: Option<Wheels<S>>,
    ) -> Self {
        let e = &wheel_ref.error;
        let outer = [
            wheel_ref.w_ref.right,
            wheel_ref.w_ref.left,
            wheel_ref.w_ref_dot.right,
            wheel_ref.w_ref_dot.left,
            e.x,
            e.y,
            e.theta,
            wheel_ref.v_d,
            wheel_ref.omega_d,
        ]
        .map(f32::to_bits);
        let velocity = [
            record.torque.right,
            record.torque.left,
            record.torque_unsat.right,
            record.torque_unsat.left,
            record.s.right,
            record.s.left,
            record.d_hat.right,
            record.d_hat.left,
        ]
        .map(S::to_word);
        let flags = u32::from(record.saturated.right)
            | (u32::from(record.saturated.left) << 1)
            | (u32::from(fault.bits()) << 8);
        let w_hat = w_hat.map_or([0; 2], |w| [w.right.to_word(), w.left.to_word()]);
        let mut w = [0u32; OUTPUT_WORDS];
        for (slot, v) in w.iter_mut().zip(
            outer
                .into_iter()
                .chain(velocity)
                .chain([flags])
                .chain(w_hat),
        ) {
            *slot = v;
        }
        Self(w)
    }

    /// The outer loop's part.
    pub fn wheel_ref(&self) -> WheelReference {
        let [wr, wl, dr, dl, ex, ey, eth, v_d, omega_d, ..] = self.0.map(f32::from_bits);
        WheelReference {
            w_ref: Wheels::new(wr, wl),
            w_ref_dot: Wheels::new(dr, dl),
            error: PoseError {
                x: ex,
                y: ey,
                theta: eth,
            },
            v_d,
            omega_d,
        }
    }

    /// The velocity law's input-fault bits (`ndo_smc::InputFault::bits`).
    pub fn fault_bits(&self) -> u8 {
        let [.., flags, _, _] = self.0;
        (flags >> 8) as u8
    }

    /// The speed estimate the law read \[rad/s\], in its scalar `S` (zero without an
    /// estimator).
    pub fn w_hat<S: WireScalar>(&self) -> Wheels<S> {
        let [.., r, l] = self.0;
        Wheels::new(S::from_word(r), S::from_word(l))
    }

    /// The velocity law's part, in its scalar `S`.
    pub fn record<S: WireScalar>(&self) -> StepRecord<S> {
        let [.., t_r, t_l, u_r, u_l, s_r, s_l, d_r, d_l, flags, _, _] = self.0;
        let s = S::from_word;
        StepRecord {
            torque: Wheels::new(s(t_r), s(t_l)),
            torque_unsat: Wheels::new(s(u_r), s(u_l)),
            s: Wheels::new(s(s_r), s(s_l)),
            d_hat: Wheels::new(s(d_r), s(d_l)),
            saturated: Wheels::new(flags & 1 != 0, flags & 2 != 0),
        }
    }

    /// Decodes a record.
    pub fn from_bytes(bytes: &[u8; OUTPUT_BYTES]) -> Self {
        Self(wire::words(bytes))
    }

    /// Encodes the record.
    pub fn to_bytes(&self) -> [u8; OUTPUT_BYTES] {
        wire::bytes(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_layout_is_little_endian_in_documented_order() {
        let x = Input {
            reference: ReferenceState {
                pose: Pose {
                    x: 1.0,
                    y: -2.0,
                    theta: 0.0,
                },
                v: -0.0,
                omega: 0.5,
                v_dot: 0.0,
                omega_dot: 0.0,
            },
            pose: Pose::default(),
            w: Wheels::new(3.5, 1.0e-45),
            counts: Wheels::new(7, u32::MAX),
        };
        let b = x.to_bytes();
        // 1.0 = 0x3F80_0000, −2.0 = 0xC000_0000, −0.0 = 0x8000_0000, 0.5 = 0x3F00_0000,
        // 3.5 = 0x4060_0000, smallest subnormal = 0x0000_0001.
        assert_eq!(b.get(..8), Some(&[0, 0, 0x80, 0x3F, 0, 0, 0, 0xC0][..]));
        assert_eq!(b.get(12..20), Some(&[0, 0, 0, 0x80, 0, 0, 0, 0x3F][..]));
        assert_eq!(b.get(32..40), Some(&[0, 0, 0x60, 0x40, 1, 0, 0, 0][..]));
        // The counters follow as plain words.
        assert_eq!(
            b.get(40..48),
            Some(&[7, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF][..])
        );
        let back = Input::from_bytes(&b);
        assert_eq!(back, x);
        assert!(back.reference.v.is_sign_negative());
    }

    #[cfg(feature = "fixed-point")]
    #[test]
    fn output_packs_fixed_point_raw_and_flags() {
        use ndo_smc::I16F16;
        let record = StepRecord {
            torque: Wheels::new(I16F16::from_bits(-1), I16F16::from_bits(0x0003_0000)),
            torque_unsat: Wheels::splat(I16F16::MAX),
            s: Wheels::splat(I16F16::MIN),
            d_hat: Wheels::default(),
            saturated: Wheels::new(false, true),
        };
        let wheel_ref = WheelReference {
            v_d: 0.8,
            ..WheelReference::default()
        };
        let w_hat = Wheels::new(I16F16::from_bits(5), I16F16::from_bits(-2));
        let o = Output::new(
            &wheel_ref,
            &record,
            InputFault::SPEED_REFERENCE,
            Some(w_hat),
        );
        // τ_R = −2⁻¹⁶ is raw −1 = 0xFFFF_FFFF; τ_L = 3.0 is raw 0x0003_0000; only the
        // left flag set gives 0b10, the speed-reference fault (bit 1) 0x200;
        // v_d 0.8 = 0x3F4C_CCCD.
        assert_eq!(o.0[9], 0xFFFF_FFFF);
        assert_eq!(o.0[10], 0x0003_0000);
        assert_eq!(o.0[11], 0x7FFF_FFFF);
        assert_eq!(o.0[13], 0x8000_0000);
        assert_eq!(o.0[17], 0x202);
        assert_eq!(o.fault_bits(), InputFault::SPEED_REFERENCE.bits());
        assert_eq!(o.0[7], 0x3F4C_CCCD);
        assert_eq!(o.record::<I16F16>(), record);
        assert_eq!((o.0[18], o.0[19]), (5, 0xFFFF_FFFE));
        assert_eq!(o.w_hat::<I16F16>(), w_hat);
        assert_eq!(o.wheel_ref(), wheel_ref);
        assert_eq!(Output::from_bytes(&o.to_bytes()), o);
        assert_eq!(o.to_bytes().get(36..40), Some(&[0xFF; 4][..]));
    }
}
