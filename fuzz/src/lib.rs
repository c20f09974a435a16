//! Shared decoding for the fuzz targets.
//!
//! [`Bytes`] reads the fuzzer's input as a stream that never fails (zeros once it runs
//! out), so every input is a valid test case and the seed corpus can be written by hand
//! (see `seeds/README.md`). Values are tagged: most decode into a plausible range, some
//! into any `f32` bit pattern (NaN, ±∞, subnormals, huge), so the fuzzer reaches both the
//! control laws and the rejection paths.

use ndo_smc::{
    Discretisation, InputLimits, KanayamaGains, ObserverGains, PiGains, PoseLimits, RobotParams,
    SmcGains, SwitchingLaw, Wheels,
};

/// A reader over the fuzzer's bytes; past the end every read gives zeros.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    /// Reads `data` from the start.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data }
    }

    /// No byte left.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((b, rest)) => {
                self.data = rest;
                *b
            }
            None => 0,
        }
    }

    fn array<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0; N];
        for b in &mut out {
            *b = self.u8();
        }
        out
    }

    /// A little-endian `u16`.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.array())
    }

    /// Any `f32` bit pattern (little-endian).
    pub fn raw_f32(&mut self) -> f32 {
        f32::from_bits(u32::from_le_bytes(self.array()))
    }

    /// A signal: tag < 200 gives `scale`·(i16 / 32768), plausible; otherwise any bit pattern.
    pub fn signal(&mut self, scale: f32) -> f32 {
        if self.u8() < 200 {
            f32::from(self.u16() as i16) / 32768.0 * scale
        } else {
            self.raw_f32()
        }
    }

    /// A parameter around `default`: tag < 128 gives `default`, < 224 gives
    /// `default`·4·(u16 / 65535) (0 to 4×), otherwise any bit pattern.
    pub fn param(&mut self, default: f32) -> f32 {
        match self.u8() {
            0..128 => default,
            128..224 => default * 4.0 * f32::from(self.u16()) / 65535.0,
            _ => self.raw_f32(),
        }
    }

    /// A wheel pair of signals.
    pub fn wheels(&mut self, scale: f32) -> Wheels<f32> {
        let right = self.signal(scale);
        Wheels::new(right, self.signal(scale))
    }
}

/// Robot parameters around the `paper-figures` preset.
pub fn robot_params(b: &mut Bytes) -> RobotParams {
    let p = RobotParams::paper_figures();
    RobotParams {
        mass: b.param(p.mass),
        yaw_inertia: b.param(p.yaw_inertia),
        wheel_radius: b.param(p.wheel_radius),
        track_width: b.param(p.track_width),
        wheel_inertia: b.param(p.wheel_inertia),
        viscous_friction: b.param(p.viscous_friction),
        torque_min: Wheels::new(b.param(-3.0), b.param(-3.0)),
        torque_max: Wheels::new(b.param(3.0), b.param(3.0)),
    }
}

/// Sliding-mode gains around Table 2.
pub fn smc_gains(b: &mut Bytes) -> SmcGains {
    let g = SmcGains::paper();
    SmcGains {
        lambda: b.param(g.lambda),
        switching_gain: b.param(g.switching_gain),
        boundary_layer: b.param(g.boundary_layer),
        law: if b.u8() & 1 == 0 {
            SwitchingLaw::BoundaryLayer
        } else {
            SwitchingLaw::Sign
        },
    }
}

/// Observer gains around l = 50 /s.
pub fn observer_gains(b: &mut Bytes) -> ObserverGains {
    ObserverGains {
        gain: b.param(50.0),
        discretisation: if b.u8() & 1 == 0 {
            Discretisation::Exact
        } else {
            Discretisation::ForwardEuler
        },
    }
}

/// PI gains around the `pid` tuning (k_p = 13.6875, k_i = 85.546875).
pub fn pi_gains(b: &mut Bytes) -> PiGains {
    PiGains {
        kp: b.param(13.6875),
        ki: b.param(85.546_875),
    }
}

/// Kanayama gains around spec §4.
pub fn kanayama_gains(b: &mut Bytes) -> KanayamaGains {
    let g = KanayamaGains::paper();
    KanayamaGains {
        kx: b.param(g.kx),
        ky: b.param(g.ky),
        ktheta: b.param(g.ktheta),
    }
}

/// Velocity-law input limits around the defaults.
pub fn input_limits(b: &mut Bytes) -> InputLimits {
    let d = InputLimits::DEFAULT;
    InputLimits {
        wheel_speed: b.param(d.wheel_speed),
        wheel_speed_ref: b.param(d.wheel_speed_ref),
        wheel_accel_ref: b.param(d.wheel_accel_ref),
    }
}

/// Outer-loop limits around the defaults.
pub fn pose_limits(b: &mut Bytes) -> PoseLimits {
    let d = PoseLimits::DEFAULT;
    PoseLimits {
        position: b.param(d.position),
        heading: b.param(d.heading),
        speed: b.param(d.speed),
        yaw_rate: b.param(d.yaw_rate),
        wheel_speed: b.param(d.wheel_speed),
    }
}
