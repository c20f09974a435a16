//! Fault handlers: report on the console and end the QEMU run with failure, so a
//! fault never leaves the emulator hanging.

use crate::semihost::{self, Console};
use cortex_m_rt::{ExceptionFrame, exception};
use ufmt::uwriteln;

#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    let _ = uwriteln!(
        Console::open(),
        "ndo-smc-pil: HardFault at pc={}",
        frame.pc()
    );
    semihost::exit(false)
}

#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    let _ = uwriteln!(
        Console::open(),
        "ndo-smc-pil: unexpected exception {}",
        irqn
    );
    semihost::exit(false)
}
