//! STM32F405RG two-wheel driver: the SMC-NDO velocity loop of `ndo-smc-app` in a
//! hardware-timer interrupt, driven over a two-way UART link (`ndo_smc_protocol::link`).
//!
//! Tasks (RTIC 2; a higher number preempts a lower one):
//!
//! | task | bound to | priority | does |
//! |---|---|---|---|
//! | `control` | TIM2 update, [`settings::CONTROL_HZ`] | 16, the device's highest (NVIC level 0) | a parameter change the idle task built, swapped in (`ndo_smc_app::link::swap_prepared`); the queued requests under the bounded-work rule (`ndo_smc_app::link::control_period`: a `SetParams` is handed to the idle task, the next waits until it is adopted), one tick, feeds the watchdog, queues answers and telemetry |
//! | `uart` | USART2 idle line or receive error, or pended by `uart_marks` (in QEMU: RX not empty) | 2 | counts ORE / FE / NE; the bytes the DMA wrote (in QEMU: the byte) → receiver (frames, session rule) → request queue |
//! | `uart_marks` | DMA1 Stream 5 half / full transfer (not in QEMU) | 2 | keeps the marks for `uart`'s drain, pends it |
//! | `idle` | — | 0 | encodes and transmits answers and telemetry on USART2 TX; builds parameter changes (`AppConfig::new`); parameter saves |
//!
//! The control task shares nothing that needs a lock: requests, frames and built
//! parameter changes cross between priorities through lock-free
//! single-producer/single-consumer queues (each end a task's local resource, split once
//! in `init`) and the link counters are atomics, so no other task can mask it. Wiring: `docs/board.md`.

#![no_std]
#![no_main]

#[cfg(not(feature = "emulation"))]
mod board;
mod clock;
mod crystal_check;
#[cfg(feature = "emulation")]
mod emulated;
mod iwdg;
mod link;
mod safe_state;
mod settings;
#[cfg(not(feature = "emulation"))]
mod store;
mod timers;
#[cfg(not(feature = "emulation"))]
mod uart_dma;

use defmt_rtt as _;

#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
mod app {
    #[cfg(not(feature = "emulation"))]
    use crate::board::Stm32f405 as Board;
    use crate::clock;
    #[cfg(feature = "emulation")]
    use crate::emulated::{Emulated as Board, StoreFlash};
    use crate::settings::{self, BUILT_SLOT, OUTGOING_QUEUE, REQUEST_QUEUE};
    #[cfg(not(feature = "emulation"))]
    use crate::store::BoardFlash as StoreFlash;
    use heapless::spsc::{Consumer, Producer, Queue};
    use ndo_smc_app::link::{self, BoardInfo, Built, Deferred, Outgoing, ParamStore, Service};
    use ndo_smc_app::{DriveOutput, Hardware};
    use ndo_smc_protocol::link::{
        BoardMessage, FaultFlags, Incoming, Receiver, ResetCause, encode_board,
    };
    #[cfg(not(feature = "emulation"))]
    use stm32f4xx_hal::qei::Qei;
    use stm32f4xx_hal::{
        pac,
        prelude::*,
        serial::{self, Serial, Tx},
        watchdog::IndependentWatchdog,
    };

    /// The drive: the link service (configuration, state) and the hardware.
    pub struct Drive {
        service: Service,
        board: Board,
    }

    #[shared]
    struct Shared {}

    #[local]
    struct Local {
        drive: Drive,
        tick_timer: TickTimer,
        watchdog: IndependentWatchdog,
        requests_in: Consumer<'static, Incoming, REQUEST_QUEUE>,
        requests_out: Producer<'static, Incoming, REQUEST_QUEUE>,
        outgoing_in: Producer<'static, Outgoing, OUTGOING_QUEUE>,
        outgoing_out: Consumer<'static, Outgoing, OUTGOING_QUEUE>,
        built_in: Producer<'static, Built, BUILT_SLOT>,
        built_out: Consumer<'static, Built, BUILT_SLOT>,
        rx: RxPath,
        tx: Tx<pac::USART2>,
        receiver: Receiver,
        store: ParamStore<StoreFlash>,
    }

    /// The control tick's timer. In QEMU its update interrupt is pended by SysTick
    /// instead: with QEMU 7.2's TIM2–5 model the counter runs past ARR and the update
    /// interrupts come a few per second, irregularly (measured; `docs/emulation.md`).
    type TickTimer = pac::TIM2;

    /// The host link's receive path: DMA into a ring on the board, a byte per interrupt
    /// in QEMU (no DMA model; `docs/emulation.md`).
    #[cfg(not(feature = "emulation"))]
    type RxPath = crate::uart_dma::DmaRx;
    #[cfg(feature = "emulation")]
    type RxPath = stm32f4xx_hal::serial::Rx<pac::USART2>;

    #[init(local = [
        requests: Queue<Incoming, REQUEST_QUEUE> = Queue::new(),
        outgoing: Queue<Outgoing, OUTGOING_QUEUE> = Queue::new(),
        built: Queue<Built, BUILT_SLOT> = Queue::new(),
    ])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let dp = cx.device;
        // Why the MCU last reset, read before `freeze` takes the RCC; then cleared, so
        // the next reset reports only its own cause.
        let csr = dp.RCC.csr().read();
        let reset_by_watchdog = csr.wdgrstf().bit_is_set();
        let reset_cause = ResetCause::from_stm32f4_csr(csr.bits());
        dp.RCC.csr().modify(|_, w| w.rmvf().set_bit());
        let (clock_config, source, verdict) = clock::start(&dp.RCC, &dp.TIM11);
        let mut rcc = dp.RCC.freeze(clock_config);
        if rcc.clocks.sysclk().raw() != clock::expected_sysclk() {
            halt_with("the clock tree did not reach SYSCLK_HZ");
        }
        let mut faults = FaultFlags::default();
        if reset_by_watchdog {
            faults = faults.with(FaultFlags::WATCHDOG_RESET);
        }
        if let Some(flag) = clock::fault(source, verdict) {
            faults = faults.with(flag);
        }

        // Parameters: the store's if valid and accepted by the builder, else defaults.
        // Validated before any output is enabled.
        let defaults = settings::defaults();
        #[cfg(not(feature = "emulation"))]
        let flash = StoreFlash::new(dp.FLASH);
        #[cfg(feature = "emulation")]
        let flash = StoreFlash::new();
        let (store, loaded) = ParamStore::open(flash, &defaults);
        let (stored, blank) = loaded.for_start();

        let gpioa = dp.GPIOA.split(&mut rcc);
        let timer_hz = clock::timer_clock_hz(&rcc.clocks);
        #[cfg(feature = "emulation")]
        let mut board = Board::new(
            crate::timers::microsecond_clock(dp.TIM5, timer_hz, &mut rcc),
            defaults.params.period_s,
        );
        #[cfg(not(feature = "emulation"))]
        let gpiob = dp.GPIOB.split(&mut rcc);
        #[cfg(not(feature = "emulation"))]
        let gpioc = dp.GPIOC.split(&mut rcc);

        #[cfg(not(feature = "emulation"))]
        let (_pwm, (c1, c2, c3, c4)) = dp.TIM8.pwm_hz(settings::PWM_HZ.Hz(), &mut rcc);
        // Encoder inputs with pull-ups (open-collector encoders and an unplugged cable
        // read high, not floating) and a digital filter (below).
        #[cfg(not(feature = "emulation"))]
        let mut board = Board {
            right_encoder: Qei::new(
                dp.TIM3,
                (
                    gpioa.pa6.into_alternate().internal_pull_up(true),
                    gpioa.pa7.into_alternate().internal_pull_up(true),
                ),
                &mut rcc,
            ),
            left_encoder: Qei::new(
                dp.TIM4,
                (
                    gpiob.pb6.into_alternate().internal_pull_up(true),
                    gpiob.pb7.into_alternate().internal_pull_up(true),
                ),
                &mut rcc,
            ),
            right_in1: c1.with(gpioc.pc6),
            right_in2: c2.with(gpioc.pc7),
            left_in1: c3.with(gpioc.pc8),
            left_in2: c4.with(gpioc.pc9),
            clock: crate::timers::microsecond_clock(dp.TIM5, timer_hz, &mut rcc),
            edges: ndo_smc_app::Wheels::new(0, 0),
        };
        #[cfg(not(feature = "emulation"))]
        crate::board::filter_encoder_inputs();
        // Each encoder's A ⊕ B (an external XOR gate) into TIM5 CH1 / CH2: the edge times.
        #[cfg(not(feature = "emulation"))]
        {
            let _right = gpioa.pa0.into_alternate::<2>().internal_pull_up(true);
            let _left = gpioa.pa1.into_alternate::<2>().internal_pull_up(true);
            crate::board::capture_edges(&board.clock);
        }

        let info = BoardInfo {
            board: settings::BOARD_NAME,
            firmware: env!("CARGO_PKG_VERSION"),
            control_hz: settings::CONTROL_HZ,
        };
        let service = match Service::start(
            stored,
            blank,
            &defaults,
            info,
            faults,
            board.read_encoders(),
            board.now_us(),
        ) {
            Ok(service) => service.with_reset_cause(reset_cause),
            Err(e) => halt_with(e),
        };
        // Safe state before the outputs are enabled; the first tick keeps it (disarmed).
        board.write_outputs(DriveOutput::Brake);
        crate::safe_state::configure(service.settings().params.safety.safe_output);
        crate::safe_state::stop_bridges_on_debug_halt();
        #[cfg(not(feature = "emulation"))]
        {
            board.right_in1.enable();
            board.right_in2.enable();
            board.left_in1.enable();
            board.left_in2.enable();
        }

        // RX with a pull-up: an unplugged adapter leaves the line idle (high) instead
        // of floating into framing errors and noise frames.
        let serial = match Serial::new(
            dp.USART2,
            (
                gpioa.pa2.into_alternate(),
                gpioa.pa3.into_alternate().internal_pull_up(true),
            ),
            serial::config::Config::default().baudrate(settings::BAUD.bps()),
            &mut rcc,
        ) {
            Ok(serial) => serial,
            Err(_) => halt_with("USART2 configuration"),
        };
        #[cfg(feature = "emulation")]
        let (tx, rx) = {
            let (tx, mut rx) = serial.split();
            rx.listen();
            (tx, rx)
        };
        #[cfg(not(feature = "emulation"))]
        let (tx, rx) = {
            let (tx, _rx) = serial.split();
            (tx, crate::uart_dma::DmaRx::start(dp.DMA1, &mut rcc))
        };

        let (requests_out, requests_in) = cx.local.requests.split();
        let (outgoing_in, outgoing_out) = cx.local.outgoing.split();
        let (built_in, built_out) = cx.local.built.split();

        let tick_timer = crate::timers::control_timer(dp.TIM2, timer_hz, &mut rcc);
        #[cfg(feature = "emulation")]
        crate::timers::start_systick(cx.core.SYST, &board.clock);

        // Last, so that a set-up error above halts without a watchdog reset loop.
        let mut watchdog = IndependentWatchdog::new(dp.IWDG);
        // Frozen while a debugger halts the core, so a breakpoint does not reset it.
        watchdog.stop_on_debug(&dp.DBGMCU, true);
        watchdog.start(settings::WATCHDOG_MS.millis());

        let pll = clock::pll_for(source);
        defmt::info!(
            "ndo-smc board: {} clock (crystal check {}), PLL M {} N {} P {} Q {}; control {} Hz, UART {} bit/s, parameters {}, start-up flags {=u16:#x}",
            source,
            verdict,
            pll.m,
            pll.n,
            pll.p,
            pll.q,
            settings::CONTROL_HZ,
            settings::BAUD,
            defmt::Debug2Format(&service.source()),
            faults.0
        );
        (
            Shared {},
            Local {
                drive: Drive { service, board },
                tick_timer,
                watchdog,
                requests_in,
                requests_out,
                outgoing_in,
                outgoing_out,
                built_in,
                built_out,
                rx,
                tx,
                receiver: Receiver::new(),
                store,
            },
        )
    }

    /// The velocity loop, at the highest priority the STM32F4's 4 NVIC priority bits
    /// allow: no interrupt but faults and NMI preempts it, and nothing it touches is
    /// locked by another task.
    #[task(
        binds = TIM2,
        priority = 16,
        local = [drive, tick_timer, watchdog, requests_in, outgoing_in, built_out, telemetry_dropped: u32 = 0]
    )]
    fn control(cx: control::Context) {
        // Clear the update flag (rc_w0: the zeros written elsewhere clear nothing set).
        cx.local.tick_timer.sr().write(|w| w.uif().clear_bit());
        control_period(
            cx.local.drive,
            cx.local.watchdog,
            cx.local.requests_in,
            cx.local.outgoing_in,
            cx.local.built_out,
            cx.local.telemetry_dropped,
        );
    }

    /// QEMU's stand-in for the TIM2 update event: SysTick pends the control interrupt
    /// (see [`TickTimer`]); the control task itself is the board's.
    #[cfg(feature = "emulation")]
    #[task(binds = SysTick, priority = 16)]
    fn emulated_tick(_: emulated_tick::Context) {
        rtic::pend(pac::Interrupt::TIM2);
    }

    /// One control period: a parameter change the idle task built, swapped in
    /// (`ndo_smc_app::link::swap_prepared`), then `ndo_smc_app::link::control_period`: the
    /// queued requests under the bounded-work rule (a `SetParams` handed to the idle task,
    /// answers only into room), one tick, the watchdog, the telemetry.
    fn control_period(
        drive: &mut Drive,
        watchdog: &mut IndependentWatchdog,
        requests_in: &mut Consumer<'static, Incoming, REQUEST_QUEUE>,
        out: &mut Producer<'static, Outgoing, OUTGOING_QUEUE>,
        built: &mut Consumer<'static, Built, BUILT_SLOT>,
        telemetry_dropped: &mut u32,
    ) {
        let dropped = *telemetry_dropped;
        if let Some(result) = crate::link::take_saved() {
            drive.service.save_finished(result);
        }
        link::swap_prepared(&mut drive.service, built, out);
        // A fault handler reads it: kept current with the parameters.
        crate::safe_state::configure(drive.service.settings().params.safety.safe_output);
        // The emulated wheels carry the encoder the parameters describe.
        #[cfg(feature = "emulation")]
        drive
            .board
            .fit_encoder(drive.service.settings().params.encoder.counts_per_rev);
        let period = link::control_period(
            &mut drive.service,
            &mut drive.board,
            requests_in,
            out,
            || {
                watchdog.feed();
                crate::link::counters(dropped)
            },
        );
        if period.telemetry_dropped {
            *telemetry_dropped = telemetry_dropped.saturating_add(1);
        }
    }

    /// Host link: the received bytes through the receiver; requests (and refusals to
    /// answer) to the control task's queue. On the board at USART2's idle line or a
    /// receive error, and when `uart_marks` pends it: the bytes the DMA wrote since the
    /// last drain; in QEMU at each byte (RXNE: no DMA model).
    #[task(binds = USART2, priority = 2, local = [rx, receiver, requests_out, dropping: bool = false])]
    fn uart(cx: uart::Context) {
        let mut queue_full = 0u32;
        let (rx, receiver, requests_out, dropping) = (
            cx.local.rx,
            cx.local.receiver,
            cx.local.requests_out,
            cx.local.dropping,
        );
        #[cfg(not(feature = "emulation"))]
        {
            crate::link::count_line_errors(crate::uart_dma::line_event());
            rx.drain(|received| match received {
                crate::uart_dma::Received::Byte(byte) => {
                    receive(byte, receiver, requests_out, dropping, &mut queue_full);
                }
                crate::uart_dma::Received::LineError => receiver.line_error(),
            });
            crate::link::publish(&receiver.counters(), queue_full, rx.laps());
        }
        #[cfg(feature = "emulation")]
        {
            loop {
                match rx.read() {
                    Ok(byte) => receive(byte, receiver, requests_out, dropping, &mut queue_full),
                    Err(nb::Error::WouldBlock) => break,
                    // Overrun, framing, noise or parity: a byte of this frame is lost.
                    Err(nb::Error::Other(e)) => {
                        crate::link::count_line_errors(crate::link::LineErrors {
                            overrun: e == serial::Error::Overrun,
                            framing: e == serial::Error::FrameFormat,
                            noise: e == serial::Error::Noise,
                        });
                        receiver.line_error();
                    }
                }
            }
            crate::link::publish(&receiver.counters(), queue_full, 0);
        }
    }

    /// The receive DMA's half and full marks (board only): kept for the drain, which
    /// `uart` runs next (a burst longer than half the buffer is drained before the idle
    /// line).
    #[cfg(not(feature = "emulation"))]
    #[task(binds = DMA1_STREAM5, priority = 2)]
    fn uart_marks(_: uart_marks::Context) {
        crate::uart_dma::take_marks();
        rtic::pend(pac::Interrupt::USART2);
    }

    /// One received byte through the receiver; what it completes to the request queue.
    fn receive(
        byte: u8,
        receiver: &mut Receiver,
        requests_out: &mut Producer<'static, Incoming, REQUEST_QUEUE>,
        dropping: &mut bool,
        queue_full: &mut u32,
    ) {
        match receiver.push(byte) {
            None => {}
            // The first dropped frame of a run goes on, for the service's NACK; the rest
            // of a burst of noise must not fill the request queue.
            Some(Incoming::Dropped(_)) if *dropping => {}
            Some(incoming) => {
                *dropping = matches!(incoming, Incoming::Dropped(_));
                if requests_out.enqueue(incoming).is_err() {
                    *queue_full += 1;
                }
            }
        }
    }

    /// The transmitter: answers and telemetry out on USART2 (blocking writes, at the
    /// lowest priority), parameter changes built, and parameter saves.
    #[idle(local = [outgoing_out, built_in, tx, store])]
    fn idle(cx: idle::Context) -> ! {
        loop {
            let Some(next) = cx.local.outgoing_out.dequeue() else {
                continue;
            };
            let message = match next {
                Outgoing::Message(message) => message,
                Outgoing::Defer(Deferred::Apply { seq, candidate }) => {
                    // Preempted by the control task as any idle work is; the answer comes
                    // from the control task once it has swapped the result in. The slot
                    // is empty: the control task hands out no second change before it has
                    // taken this one.
                    let built = Built::new(seq, &candidate, settings::CONTROL_HZ);
                    let _ = cx.local.built_in.enqueue(built);
                    continue;
                }
                Outgoing::Defer(Deferred::Save { seq, settings }) => {
                    let stretched = crate::iwdg::stretch();
                    let result = cx.local.store.save(&settings);
                    crate::iwdg::restore(stretched);
                    crate::link::saved(result.map_err(|_| ()));
                    Service::saved(seq, result)
                }
                Outgoing::Defer(Deferred::Restart { ack, erase }) => {
                    if erase {
                        let stretched = crate::iwdg::stretch();
                        let erased = cx.local.store.erase_all();
                        crate::iwdg::restore(stretched);
                        if erased.is_err() {
                            defmt::error!("factory reset: erasing the store failed");
                        }
                    }
                    send(cx.local.tx, &ack);
                    // The answer's last byte has left the shift register: restart.
                    while !cx.local.tx.is_tx_empty() {}
                    cortex_m::peripheral::SCB::sys_reset();
                }
            };
            send(cx.local.tx, &message);
        }
    }

    /// Encodes and transmits one message (blocking, the idle task's).
    fn send(tx: &mut Tx<pac::USART2>, message: &BoardMessage) {
        if let Ok(frame) = encode_board(message) {
            for &byte in frame.iter() {
                // Blocks only until the transmit register is free (≤ 10 µs at 1 Mbit/s).
                let _ = nb::block!(tx.write(byte));
            }
        }
    }

    /// Configuration errors end here: logged, outputs never enabled, no control loop.
    fn halt_with(error: impl defmt::Format) -> ! {
        loop {
            defmt::error!("ndo-smc board not started: {}", error);
            cortex_m::asm::delay(clock::expected_sysclk());
        }
    }
}
