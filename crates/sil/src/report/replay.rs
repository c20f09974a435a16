//! Controller inputs and outputs of a closed-loop run, for the firmware's trace replay.
//!
//! One [`ReplayRecord`] per control period: everything the outer loop and the velocity
//! law consume (the [`Observation`]) and everything the host computed from it (the
//! [`ControlOutput`]). Files are headerless sequences of [`RECORD_BYTES`]-byte records of
//! little-endian `f32` fields in the order of [`INPUT_FIELDS`] then [`OUTPUT_FIELDS`];
//! `docs/sil.md` has the table. A firmware build of the same controller fed the inputs
//! must reproduce the outputs (bit for bit, where it uses the same `f32`/`libm` code).

use crate::sim::closed_loop::{LoopError, LoopSetup, simulate_with};
use crate::sim::law::{ControlLaw, ControlOutput, Observation};
use crate::sim::trace::Trace;
use ndo_smc::{Pose, PoseError, ReferenceState, StepRecord, WheelReference, Wheels};

/// Input fields of a record, in file order (units: m, rad, m/s, rad/s).
pub const INPUT_FIELDS: [&str; 10] = [
    "x_r", "y_r", "theta_r", "v_r", "omega_r", "x", "y", "theta", "w_r", "w_l",
];

/// Output fields of a record, in file order (units: rad/s, rad/s², m, rad, N m, 0/1):
/// the core's names of a cascade step's values, which the PIL kernel's replay uses too.
pub const OUTPUT_FIELDS: [&str; 17] = ndo_smc::CASCADE_SIGNALS;

/// Number of `f32` fields per record: inputs, outputs, then the saturation flags
/// (`sat_r`, `sat_l` as 0.0 / 1.0).
pub const RECORD_FIELDS: usize = INPUT_FIELDS.len() + OUTPUT_FIELDS.len() + 2;

/// Bytes per record.
pub const RECORD_BYTES: usize = 4 * RECORD_FIELDS;

/// One control period's controller inputs and host outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReplayRecord {
    /// What the controller read.
    pub input: Observation,
    /// What the host controller returned.
    pub output: ControlOutput,
}

/// Why a replay file cannot be decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("replay data of {len} bytes is not a whole number of {RECORD_BYTES}-byte records")]
pub struct ReplayError {
    /// Length of the data \[bytes\].
    pub len: usize,
}

fn flag(b: bool) -> f32 {
    if b { 1.0 } else { 0.0 }
}

impl ReplayRecord {
    /// The record's fields in file order.
    pub fn fields(&self) -> [f32; RECORD_FIELDS] {
        let i = &self.input;
        let o = &self.output;
        let (wr, rec) = (&o.wheel_ref, &o.record);
        [
            i.reference.pose.x,
            i.reference.pose.y,
            i.reference.pose.theta,
            i.reference.v,
            i.reference.omega,
            i.pose.x,
            i.pose.y,
            i.pose.theta,
            i.w.right,
            i.w.left,
            wr.w_ref.right,
            wr.w_ref.left,
            wr.w_ref_dot.right,
            wr.w_ref_dot.left,
            wr.error.x,
            wr.error.y,
            wr.error.theta,
            wr.v_d,
            wr.omega_d,
            rec.torque.right,
            rec.torque.left,
            rec.torque_unsat.right,
            rec.torque_unsat.left,
            rec.s.right,
            rec.s.left,
            rec.d_hat.right,
            rec.d_hat.left,
            flag(rec.saturated.right),
            flag(rec.saturated.left),
        ]
    }

    /// The record from its fields in file order; `k` is the period index.
    pub fn from_fields(k: usize, f: &[f32; RECORD_FIELDS]) -> Self {
        let w = |a: f32, b: f32| Wheels::new(a, b);
        Self {
            input: Observation {
                k,
                reference: ReferenceState {
                    pose: Pose {
                        x: f[0],
                        y: f[1],
                        theta: f[2],
                    },
                    v: f[3],
                    omega: f[4],
                    v_dot: 0.0,
                    omega_dot: 0.0,
                },
                pose: Pose {
                    x: f[5],
                    y: f[6],
                    theta: f[7],
                },
                w: w(f[8], f[9]),
                counts: None,
                edges: None,
            },
            output: ControlOutput {
                wheel_ref: WheelReference {
                    w_ref: w(f[10], f[11]),
                    w_ref_dot: w(f[12], f[13]),
                    error: PoseError {
                        x: f[14],
                        y: f[15],
                        theta: f[16],
                    },
                    v_d: f[17],
                    omega_d: f[18],
                },
                record: StepRecord {
                    torque: w(f[19], f[20]),
                    torque_unsat: w(f[21], f[22]),
                    s: w(f[23], f[24]),
                    d_hat: w(f[25], f[26]),
                    saturated: Wheels::new(f[27] != 0.0, f[28] != 0.0),
                },
                w_estimate: None,
            },
        }
    }
}

/// Records as the file's bytes.
pub fn encode(records: &[ReplayRecord]) -> Vec<u8> {
    let mut out = Vec::with_capacity(records.len() * RECORD_BYTES);
    for r in records {
        for v in r.fields() {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// Records from the file's bytes (k = position in the file).
pub fn decode(bytes: &[u8]) -> Result<Vec<ReplayRecord>, ReplayError> {
    if !bytes.len().is_multiple_of(RECORD_BYTES) {
        return Err(ReplayError { len: bytes.len() });
    }
    Ok(bytes
        .chunks_exact(RECORD_BYTES)
        .enumerate()
        .map(|(k, chunk)| {
            let mut f = [0.0f32; RECORD_FIELDS];
            for (v, b) in f.iter_mut().zip(chunk.chunks_exact(4)) {
                *v = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            }
            ReplayRecord::from_fields(k, &f)
        })
        .collect())
}

/// Runs the closed loop and records every period's controller inputs and outputs.
pub fn record_controller_inputs(
    setup: &LoopSetup,
    law: &mut dyn ControlLaw,
    has_observer: bool,
) -> Result<(Trace, Vec<ReplayRecord>), LoopError> {
    let mut records = Vec::with_capacity(setup.steps);
    let trace = simulate_with(setup, law, has_observer, |input, output| {
        // The speeds the law used (with an encoder, its estimate): the replayed law
        // reads them, so the record replays the cascade after the estimator.
        records.push(ReplayRecord {
            input: Observation {
                w: output.speed_used(input),
                counts: None,
                edges: None,
                ..*input
            },
            output: ControlOutput {
                w_estimate: None,
                ..*output
            },
        });
    })?;
    Ok((trace, records))
}

/// Feeds recorded inputs to `law` open loop and returns the first period whose output
/// differs in any bit from the recorded one, with the field name; `None` if all agree.
pub fn replay_mismatch(
    law: &mut dyn ControlLaw,
    records: &[ReplayRecord],
) -> Option<(usize, &'static str)> {
    let names = INPUT_FIELDS
        .iter()
        .chain(OUTPUT_FIELDS.iter())
        .chain(["sat_r", "sat_l"].iter());
    let names: Vec<&'static str> = names.copied().collect();
    for r in records {
        let got = ReplayRecord {
            input: r.input,
            output: law.step(&r.input),
        }
        .fields();
        let want = r.fields();
        if let Some(i) = (0..RECORD_FIELDS).find(|&i| got[i].to_bits() != want[i].to_bits()) {
            return Some((r.input.k, names[i]));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_layout_is_29_little_endian_f32() {
        assert_eq!(RECORD_FIELDS, 29);
        assert_eq!(RECORD_BYTES, 116);
        let mut f = [0.0f32; RECORD_FIELDS];
        for (i, v) in f.iter_mut().enumerate() {
            *v = i as f32 + 0.5;
        }
        f[27] = 1.0;
        f[28] = 0.0;
        let r = ReplayRecord::from_fields(3, &f);
        assert_eq!(r.input.pose.theta, 7.5);
        assert_eq!(r.output.record.torque.left, 20.5);
        assert!(r.output.record.saturated.right && !r.output.record.saturated.left);
        let bytes = encode(&[r]);
        assert_eq!(bytes.len(), RECORD_BYTES);
        // Field 1 (y_r = 1.5) is bytes 4..8, little-endian: 0x3FC00000.
        assert_eq!(&bytes[4..8], &[0x00, 0x00, 0xC0, 0x3F]);
        let back = decode(&bytes).unwrap();
        assert_eq!(back[0].fields(), f);
        assert_eq!(back[0].input.k, 0);
        assert_eq!(decode(&bytes[..5]), Err(ReplayError { len: 5 }));
    }
}
