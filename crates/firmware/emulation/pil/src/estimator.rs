//! `<image> estimator <output>`: the board's speed estimator stepped on the kernel's
//! fixed wheel motion (`ndo_smc_pil_kernel::estimator`), every run of `RUNS` in turn,
//! each call (both wheels) between the probe markers. For every step the output file
//! gets three little-endian words: the run's number and the two estimates' wire words,
//! which the host (`pil-host/src/estimator.rs`) compares with its own run bit for bit.

use crate::probe;
use crate::semihost::{HostError, HostFile, Mode};
use ndo_smc::ConfigError;
#[cfg(feature = "fixed-point")]
use ndo_smc::I16F16;
use ndo_smc_pil_kernel::estimator::{RUNS, run};
use ndo_smc_pil_kernel::{ScalarKind, Window};

/// Steps buffered between writes to the host file.
const CHUNK: usize = 125;
const RECORD: usize = 12;

/// Why an estimator run stopped.
pub enum EstimatorError {
    /// A host file.
    Host(HostError),
    /// The core rejected the board's estimator settings.
    Config,
    /// A run in a scalar this build leaves out.
    #[cfg(not(feature = "fixed-point"))]
    NotBuilt,
}

impl From<HostError> for EstimatorError {
    fn from(e: HostError) -> Self {
        Self::Host(e)
    }
}

impl From<ConfigError> for EstimatorError {
    fn from(_: ConfigError) -> Self {
        Self::Config
    }
}

impl EstimatorError {
    /// A short text for the console.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Host(h) => h.as_str(),
            Self::Config => "the core rejected the estimator's settings",
            #[cfg(not(feature = "fixed-point"))]
            Self::NotBuilt => "this build leaves out the Q16.16 estimator",
        }
    }
}

/// Brackets each step with the instruction-count markers.
struct Markers;

impl Window for Markers {
    fn measure<T, U>(&mut self, input: T, f: impl FnOnce(T) -> U) -> U {
        probe::measure(input, f)
    }
}

/// Buffered records to the host file.
struct Sink {
    dst: HostFile,
    buf: [u8; CHUNK * RECORD],
    len: usize,
}

impl Sink {
    fn push(&mut self, words: [u32; 3]) -> Result<(), EstimatorError> {
        if self.len + RECORD > self.buf.len() {
            self.flush()?;
        }
        if let Some(slot) = self.buf.get_mut(self.len..self.len + RECORD) {
            let (chunks, _) = slot.as_chunks_mut::<4>();
            for (c, w) in chunks.iter_mut().zip(words) {
                *c = w.to_le_bytes();
            }
            self.len += RECORD;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), EstimatorError> {
        if let Some(bytes) = self.buf.get(..self.len) {
            self.dst.write_all(bytes)?;
        }
        self.len = 0;
        Ok(())
    }
}

/// Runs every estimator run; returns the steps measured.
pub fn run_all(output: &str) -> Result<u32, EstimatorError> {
    let mut sink = Sink {
        dst: HostFile::open(output, Mode::WriteBinary)?,
        buf: [0; CHUNK * RECORD],
        len: 0,
    };
    let mut steps = 0u32;
    for (i, r) in (0u32..).zip(RUNS) {
        let mut out = |w: [u32; 2]| {
            steps += 1;
            sink.push([i, w[0], w[1]])
        };
        match r.scalar {
            ScalarKind::F32 => run::<f32, _, _>(r.kind, &mut Markers, &mut out)?,
            #[cfg(feature = "fixed-point")]
            ScalarKind::I16F16 => run::<I16F16, _, _>(r.kind, &mut Markers, &mut out)?,
            #[cfg(not(feature = "fixed-point"))]
            ScalarKind::I16F16 => return Err(EstimatorError::NotBuilt),
        }
    }
    sink.flush()?;
    Ok(steps)
}
