//! The register-free halves of two of the board's MCU drivers, here so that the host
//! tests cover them (the board crate builds for thumbv7em only): the crystal's frequency
//! check at start-up ([`clock_check`]) and the UART's DMA receive ring ([`dma_ring`]).
//! Neither knows the STM32F4's registers; the board reads those and passes numbers in.
//!
//! Layers: `clock_check` and `dma_ring` import nothing of this crate.

pub mod clock_check;
pub mod dma_ring;
