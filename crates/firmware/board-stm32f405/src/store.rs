//! The parameter store's flash: sectors 10 and 11 (128 KiB each, at 0x080C_0000 and
//! 0x080E_0000), outside the image (`memory-stm32f405.x` ends the code at 768 KiB).
//!
//! Erasing a 128 KiB sector takes 1–2 s and stalls every flash read, so the CPU (and
//! the control interrupt) stops meanwhile: saves are refused while the drive runs, and
//! the watchdog is stretched around them (see `main.rs`).

use ndo_smc_app::link::{Flash, FlashError};
use stm32f4xx_hal::flash::FlashExt;
use stm32f4xx_hal::pac::FLASH;

/// First store sector.
const SECTOR: [u8; 2] = [10, 11];
/// Their offsets from the start of flash \[bytes\].
const OFFSET: [usize; 2] = [0xC_0000, 0xE_0000];

/// The two store sectors.
pub struct BoardFlash {
    flash: FLASH,
}

impl BoardFlash {
    /// Takes the flash controller.
    pub fn new(flash: FLASH) -> Self {
        Self { flash }
    }
}

fn offset(slot: usize) -> Result<usize, FlashError> {
    OFFSET.get(slot).copied().ok_or(FlashError)
}

impl Flash for BoardFlash {
    fn read(&mut self, slot: usize, buf: &mut [u8]) -> Result<(), FlashError> {
        let start = offset(slot)?;
        let src = self
            .flash
            .read()
            .get(start..start + buf.len())
            .ok_or(FlashError)?;
        buf.copy_from_slice(src);
        Ok(())
    }

    fn erase(&mut self, slot: usize) -> Result<(), FlashError> {
        let sector = *SECTOR.get(slot).ok_or(FlashError)?;
        self.flash.unlocked().erase(sector).map_err(|_| FlashError)
    }

    fn program(&mut self, slot: usize, data: &[u8]) -> Result<(), FlashError> {
        let start = offset(slot)?;
        self.flash
            .unlocked()
            .program(start, data.iter())
            .map_err(|_| FlashError)?;
        let written = self
            .flash
            .read()
            .get(start..start + data.len())
            .ok_or(FlashError)?;
        if written == data {
            Ok(())
        } else {
            Err(FlashError)
        }
    }
}
