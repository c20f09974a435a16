//! The parameter store: two slots, each a versioned, checksummed record, written
//! alternately, so a power cut during a save leaves the previous record readable.
//!
//! Record layout (little endian):
//!
//! | bytes | field |
//! |---|---|
//! | 4 | magic `NDOP` |
//! | 2 | [`STORE_FORMAT`] |
//! | 2 | body length n |
//! | 4 | generation (one more than the record it replaces) |
//! | n | body: postcard of every parameter group, in `ParamGroup::ALL` order |
//! | 4 | CRC-32 of everything before it |
//!
//! The CRC comes last, so a record cut short anywhere fails it. A save erases and
//! writes the slot that does not hold the newest valid record; loading takes the valid
//! record with the newer generation (serial-number arithmetic, so the count may wrap).

use ndo_smc_protocol::CRC;
use ndo_smc_protocol::link::{ParamGroup, Params};

use super::{Settings, apply_group, group_of};

/// Version of the record layout and body; a record of another format is not read
/// (format 1 counted the encoder per motor revolution and had no speed estimator;
/// format 2 had no `encoder.polarity_confirmed`: a board updated from it starts on its
/// defaults, unconfirmed, and is commissioned again).
pub const STORE_FORMAT: u16 = 3;
/// Largest record \[bytes\]; a slot must hold at least this.
pub const RECORD_MAX: usize = 256;

const MAGIC: [u8; 4] = *b"NDOP";
const HEADER: usize = 12;
const CRC_LEN: usize = 4;

/// A flash device holding two slots of at least [`RECORD_MAX`] bytes. NOR semantics:
/// erased bytes read `0xFF`, programming can only clear bits.
pub trait Flash {
    /// Reads `buf.len()` bytes of `slot` (0 or 1) from its start.
    ///
    /// # Errors
    /// [`FlashError`] if the device refuses.
    fn read(&mut self, slot: usize, buf: &mut [u8]) -> Result<(), FlashError>;
    /// Erases `slot` to `0xFF`.
    ///
    /// # Errors
    /// [`FlashError`] if the device refuses or the erase does not verify.
    fn erase(&mut self, slot: usize) -> Result<(), FlashError>;
    /// Programs `data` at the start of erased `slot`.
    ///
    /// # Errors
    /// [`FlashError`] if the device refuses or the write does not verify.
    fn program(&mut self, slot: usize, data: &[u8]) -> Result<(), FlashError>;
}

/// The flash device failed (erase, program or verify).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FlashError;

/// Why a save failed. The other slot still holds the previous record.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum StoreError {
    /// The settings do not serialise into [`RECORD_MAX`] bytes (cannot happen for
    /// finite settings; kept so that a save never panics).
    TooLarge,
    /// The flash device failed.
    Flash,
}

impl core::fmt::Display for StoreError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StoreError::TooLarge => f.write_str("settings do not fit a record"),
            StoreError::Flash => f.write_str("flash erase or program failed"),
        }
    }
}

/// What the store held at start-up.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Loaded {
    /// A valid record: its settings (applied over the defaults given to
    /// [`ParamStore::open`]) and generation.
    Stored {
        /// The settings.
        settings: Settings,
        /// Its generation.
        generation: u32,
    },
    /// Both slots erased.
    Blank,
    /// Something written, but no slot passed the magic, format, length and CRC checks.
    Corrupt,
}

impl Loaded {
    /// What [`super::Service::start`] takes: the stored settings with their generation,
    /// if valid, and whether the store was blank.
    pub fn for_start(self) -> (Option<(Settings, u32)>, bool) {
        match self {
            Loaded::Stored {
                settings,
                generation,
            } => (Some((settings, generation)), false),
            Loaded::Blank => (None, true),
            Loaded::Corrupt => (None, false),
        }
    }
}

/// The two-slot store over a [`Flash`].
#[derive(Debug)]
pub struct ParamStore<F> {
    flash: F,
    /// Slot and generation of the newest valid record.
    newest: Option<(usize, u32)>,
}

impl<F: Flash> ParamStore<F> {
    /// Reads both slots; settings are applied over `defaults` (whose control period
    /// they never change).
    pub fn open(mut flash: F, defaults: &Settings) -> (Self, Loaded) {
        let mut newest: Option<(usize, u32, Settings)> = None;
        let mut blank = true;
        for slot in 0..2 {
            let mut buf = [0u8; RECORD_MAX];
            if flash.read(slot, &mut buf).is_err() {
                blank = false;
                continue;
            }
            if buf.iter().any(|&b| b != 0xFF) {
                blank = false;
            }
            if let Some((generation, settings)) = parse(&buf, defaults) {
                let newer = match newest {
                    Some((_, g, _)) => is_newer(generation, g),
                    None => true,
                };
                if newer {
                    newest = Some((slot, generation, settings));
                }
            }
        }
        let loaded = match newest {
            Some((_, generation, settings)) => Loaded::Stored {
                settings,
                generation,
            },
            None if blank => Loaded::Blank,
            None => Loaded::Corrupt,
        };
        let store = Self {
            flash,
            newest: newest.map(|(slot, generation, _)| (slot, generation)),
        };
        (store, loaded)
    }

    /// Writes `settings` to the slot not holding the newest record; returns its
    /// generation.
    ///
    /// # Errors
    /// [`StoreError`]; the newest record before the call is still intact.
    pub fn save(&mut self, settings: &Settings) -> Result<u32, StoreError> {
        let (slot, generation) = match self.newest {
            Some((slot, generation)) => (1 - slot, generation.wrapping_add(1)),
            None => (0, 1),
        };
        let mut record = [0xFFu8; RECORD_MAX];
        let len = build(settings, generation, &mut record)?;
        self.flash
            .erase(slot)
            .map_err(|FlashError| StoreError::Flash)?;
        self.flash
            .program(slot, record.get(..len).ok_or(StoreError::TooLarge)?)
            .map_err(|FlashError| StoreError::Flash)?;
        self.newest = Some((slot, generation));
        Ok(generation)
    }

    /// Erases both slots (a factory reset): the next start finds the store blank.
    ///
    /// # Errors
    /// [`StoreError::Flash`] if an erase fails (the other slot may still hold a record).
    pub fn erase_all(&mut self) -> Result<(), StoreError> {
        for slot in 0..2 {
            self.flash
                .erase(slot)
                .map_err(|FlashError| StoreError::Flash)?;
        }
        self.newest = None;
        Ok(())
    }

    /// The flash device (for tests and diagnostics).
    pub fn flash_mut(&mut self) -> &mut F {
        &mut self.flash
    }
}

/// `a` is newer than `b` in serial-number arithmetic.
fn is_newer(a: u32, b: u32) -> bool {
    (1..=i32::MAX.cast_unsigned()).contains(&a.wrapping_sub(b))
}

/// Serialises the record into `out`; returns its length.
fn build(settings: &Settings, generation: u32, out: &mut [u8]) -> Result<usize, StoreError> {
    let groups = ParamGroup::ALL.map(|g| group_of(settings, g));
    let body_room = out
        .get_mut(HEADER..RECORD_MAX - CRC_LEN)
        .ok_or(StoreError::TooLarge)?;
    let n = postcard::to_slice(&groups, body_room)
        .map_err(|_| StoreError::TooLarge)?
        .len();
    let n16 = u16::try_from(n).map_err(|_| StoreError::TooLarge)?;
    let mut header = [0u8; HEADER];
    for (dst, src) in header.iter_mut().zip(
        MAGIC
            .iter()
            .chain(&STORE_FORMAT.to_le_bytes())
            .chain(&n16.to_le_bytes())
            .chain(&generation.to_le_bytes()),
    ) {
        *dst = *src;
    }
    out.get_mut(..HEADER)
        .ok_or(StoreError::TooLarge)?
        .copy_from_slice(&header);
    let end = HEADER + n;
    let crc = CRC.checksum(out.get(..end).ok_or(StoreError::TooLarge)?);
    out.get_mut(end..end + CRC_LEN)
        .ok_or(StoreError::TooLarge)?
        .copy_from_slice(&crc.to_le_bytes());
    Ok(end + CRC_LEN)
}

/// Reads a record: its generation and the settings, or `None` if any check fails.
fn parse(buf: &[u8], defaults: &Settings) -> Option<(u32, Settings)> {
    let header = buf.get(..HEADER)?;
    if header.get(..4)? != MAGIC {
        return None;
    }
    let word16 = |i: usize| Some(u16::from_le_bytes([*header.get(i)?, *header.get(i + 1)?]));
    if word16(4)? != STORE_FORMAT {
        return None;
    }
    let n = usize::from(word16(6)?);
    let generation = u32::from_le_bytes(header.get(8..12)?.try_into().ok()?);
    let end = HEADER.checked_add(n)?;
    let crc = u32::from_le_bytes(buf.get(end..end + CRC_LEN)?.try_into().ok()?);
    if CRC.checksum(buf.get(..end)?) != crc {
        return None;
    }
    let groups: [Params; 7] = postcard::from_bytes(buf.get(HEADER..end)?).ok()?;
    // Each group in its place, and every value finite.
    let in_order = groups
        .iter()
        .zip(ParamGroup::ALL)
        .all(|(p, g)| p.group() == g && p.is_finite());
    if !in_order {
        return None;
    }
    let settings = groups
        .iter()
        .fold(*defaults, |s, group| apply_group(&s, group));
    Some((generation, settings))
}

/// Two slots in RAM with NOR semantics, for host tests and the emulated board (which
/// then forgets them at every reset). `cut_after` simulates a power cut: programming
/// stops after that many more bytes.
#[derive(Clone, Debug)]
pub struct RamFlash<const N: usize> {
    /// The two slots' bytes.
    pub slots: [[u8; N]; 2],
    /// Bytes still programmed before the simulated power cut (`None`: no cut).
    pub cut_after: Option<usize>,
}

impl<const N: usize> RamFlash<N> {
    /// Both slots erased.
    pub const fn new() -> Self {
        Self {
            slots: [[0xFF; N]; 2],
            cut_after: None,
        }
    }
}

impl<const N: usize> Default for RamFlash<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Flash for RamFlash<N> {
    fn read(&mut self, slot: usize, buf: &mut [u8]) -> Result<(), FlashError> {
        let src = self.slots.get(slot).ok_or(FlashError)?;
        buf.copy_from_slice(src.get(..buf.len()).ok_or(FlashError)?);
        Ok(())
    }

    fn erase(&mut self, slot: usize) -> Result<(), FlashError> {
        if self.cut_after == Some(0) {
            return Err(FlashError);
        }
        *self.slots.get_mut(slot).ok_or(FlashError)? = [0xFF; N];
        Ok(())
    }

    fn program(&mut self, slot: usize, data: &[u8]) -> Result<(), FlashError> {
        let dst = self.slots.get_mut(slot).ok_or(FlashError)?;
        for (i, &b) in data.iter().enumerate() {
            if let Some(left) = self.cut_after.as_mut() {
                if *left == 0 {
                    return Err(FlashError);
                }
                *left -= 1;
            }
            // NOR: programming clears bits only.
            *dst.get_mut(i).ok_or(FlashError)? &= b;
        }
        Ok(())
    }
}
