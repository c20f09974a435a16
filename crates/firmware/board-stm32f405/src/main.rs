//! STM32F405RG two-wheel driver: the SMC-NDO velocity loop of `ndo-smc-app` in a
//! hardware-timer interrupt, wheel-speed references from a host over UART.
//!
//! Tasks (RTIC 2; a higher number preempts a lower one):
//!
//! | task | bound to | priority | does |
//! |---|---|---|---|
//! | `control` | TIM7 update, [`settings::CONTROL_HZ`] | 16, the device's highest (NVIC level 0) | one `AppConfig::tick`, feeds the watchdog, queues every [`settings::TELEMETRY_EVERY`]-th record |
//! | `uart` | USART2 RX not empty | 2 | bytes → protocol decoder → command queue |
//! | `idle` | — | 0 | telemetry over defmt-rtt |
//!
//! The control task shares nothing that needs a lock: commands and telemetry cross
//! between priorities through lock-free single-producer/single-consumer queues, so no
//! other task can mask it. Wiring: `docs/firmware.md` ("Board firmware").

#![no_std]
#![no_main]

mod board;
mod link;
mod settings;

use defmt_rtt as _;
use panic_probe as _;

#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
mod app {
    use crate::board::Stm32f405;
    use crate::link::LinkStatus;
    use crate::settings::{self, COMMAND_QUEUE, TELEMETRY_QUEUE};
    use heapless::spsc::{Consumer, Producer, Queue};
    use ndo_smc_app::{AppConfig, AppState, Command, Hardware, TickRecord};
    use ndo_smc_protocol::Decoder;
    use stm32f4xx_hal::{
        pac,
        prelude::*,
        qei::Qei,
        rcc::{self, Config},
        serial::{self, Rx, Serial},
        timer::{CounterHz, Event, Flag},
        watchdog::IndependentWatchdog,
    };

    /// One telemetry line: the tick and the references the drive refused so far.
    #[derive(Clone, Copy, Debug, defmt::Format)]
    pub struct Telemetry {
        tick: TickRecord,
        rejected_commands: u32,
    }

    /// The drive: validated configuration, state and hardware.
    pub struct Drive {
        config: AppConfig<f32>,
        state: AppState<f32>,
        board: Stm32f405,
    }

    #[shared]
    struct Shared {
        link: LinkStatus,
    }

    #[local]
    struct Local {
        drive: Drive,
        tick_timer: CounterHz<pac::TIM7>,
        watchdog: IndependentWatchdog,
        commands_in: Consumer<'static, Command, COMMAND_QUEUE>,
        commands_out: Producer<'static, Command, COMMAND_QUEUE>,
        telemetry_in: Producer<'static, Telemetry, TELEMETRY_QUEUE>,
        telemetry_out: Consumer<'static, Telemetry, TELEMETRY_QUEUE>,
        rx: Rx<pac::USART2>,
        decoder: Decoder,
    }

    #[init(local = [
        commands: Queue<Command, COMMAND_QUEUE> = Queue::new(),
        telemetry: Queue<Telemetry, TELEMETRY_QUEUE> = Queue::new(),
    ])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let dp = cx.device;
        // Why the MCU last reset, read before `freeze` takes the RCC; then cleared, so
        // the next reset reports only its own cause. A watchdog reset means the control
        // loop stopped: the drive comes up disarmed either way, this says why.
        let reset_by_watchdog = dp.RCC.csr().read().wdgrstf().bit_is_set();
        dp.RCC.csr().modify(|_, w| w.rmvf().set_bit());
        let mut rcc = dp.RCC.freeze(
            Config::hse(settings::HSE_HZ.Hz())
                .sysclk(settings::SYSCLK_HZ.Hz())
                .pclk1(settings::PCLK1_HZ.Hz())
                .pclk2(settings::PCLK2_HZ.Hz()),
        );

        // Validate before any output is enabled: with a bad configuration the bridge
        // pins stay in their reset state (inputs; the bridges' pull-downs coast).
        let config = match AppConfig::<f32>::new(&settings::app_params()) {
            Ok(config) => config,
            Err(e) => halt_with(e),
        };

        let gpioa = dp.GPIOA.split(&mut rcc);
        let gpiob = dp.GPIOB.split(&mut rcc);
        let gpioc = dp.GPIOC.split(&mut rcc);

        let (_pwm, (c1, c2, c3, c4)) = dp.TIM8.pwm_hz(settings::PWM_HZ.Hz(), &mut rcc);
        let mut board = Stm32f405 {
            right_encoder: Qei::new(dp.TIM3, (gpioa.pa6, gpioa.pa7), &mut rcc),
            left_encoder: Qei::new(dp.TIM4, (gpiob.pb6, gpiob.pb7), &mut rcc),
            right_in1: c1.with(gpioc.pc6),
            right_in2: c2.with(gpioc.pc7),
            left_in1: c3.with(gpioc.pc8),
            left_in2: c4.with(gpioc.pc9),
            clock: microsecond_clock(dp.TIM5, &mut rcc),
        };
        let state = AppState::new(&config, board.read_encoders(), board.now_us());
        // Safe state before the outputs are enabled; the first tick keeps it (disarmed).
        board.write_outputs(ndo_smc_app::DriveOutput::Brake);
        board.right_in1.enable();
        board.right_in2.enable();
        board.left_in1.enable();
        board.left_in2.enable();

        let mut rx: Rx<pac::USART2> = match Serial::rx(
            dp.USART2,
            gpioa.pa3,
            serial::config::Config::default().baudrate(settings::BAUD.bps()),
            &mut rcc,
        ) {
            Ok(rx) => rx,
            Err(_) => halt_with("USART2 configuration"),
        };
        rx.listen();

        let (commands_out, commands_in) = cx.local.commands.split();
        let (telemetry_in, telemetry_out) = cx.local.telemetry.split();

        let mut tick_timer = dp.TIM7.counter_hz(&mut rcc);
        if tick_timer.start(settings::CONTROL_HZ.Hz()).is_err() {
            halt_with("TIM7 cannot run at CONTROL_HZ");
        }
        tick_timer.listen(Event::Update);

        // Last, so that a set-up error above halts without a watchdog reset loop. The
        // first tick comes after `init` returns (RTIC runs it with interrupts off).
        let mut watchdog = IndependentWatchdog::new(dp.IWDG);
        // Frozen while a debugger halts the core, so a breakpoint does not reset it.
        watchdog.stop_on_debug(&dp.DBGMCU, true);
        watchdog.start(settings::WATCHDOG_MS.millis());

        if reset_by_watchdog {
            defmt::warn!("ndo-smc board: the last reset was the independent watchdog's");
        }
        defmt::info!(
            "ndo-smc board: control {} Hz, PWM {} Hz, UART {} bit/s, telemetry every {} ticks",
            settings::CONTROL_HZ,
            settings::PWM_HZ,
            settings::BAUD,
            settings::TELEMETRY_EVERY
        );
        (
            Shared {
                link: LinkStatus::default(),
            },
            Local {
                drive: Drive {
                    config,
                    state,
                    board,
                },
                tick_timer,
                watchdog,
                commands_in,
                commands_out,
                telemetry_in,
                telemetry_out,
                rx,
                decoder: Decoder::new(),
            },
        )
    }

    /// The velocity loop, at the highest priority the STM32F4's 4 NVIC priority bits
    /// allow: no interrupt but faults and NMI preempts it, and nothing it touches is
    /// locked by another task.
    #[task(
        binds = TIM7,
        priority = 16,
        local = [drive, tick_timer, watchdog, commands_in, telemetry_in, decimation: u32 = 0]
    )]
    fn control(cx: control::Context) {
        cx.local.tick_timer.clear_flags(Flag::Update);
        let drive = cx.local.drive;
        let commands = &mut *cx.local.commands_in;
        let tick = drive.config.tick(
            &mut drive.state,
            &mut drive.board,
            core::iter::from_fn(|| commands.dequeue()),
        );
        cx.local.watchdog.feed();
        *cx.local.decimation += 1;
        if *cx.local.decimation >= settings::TELEMETRY_EVERY {
            *cx.local.decimation = 0;
            // A full queue (idle starved or the probe slow) drops the record.
            let _ = cx.local.telemetry_in.enqueue(Telemetry {
                tick,
                rejected_commands: drive.state.rejected_commands(),
            });
        }
    }

    /// Host link: every received byte through the decoder; accepted messages to the
    /// control task's queue.
    #[task(binds = USART2, priority = 2, local = [rx, decoder, commands_out], shared = [link])]
    fn uart(mut cx: uart::Context) {
        let mut queue_full = 0u32;
        loop {
            match cx.local.rx.read() {
                Ok(byte) => {
                    if let Some(Ok(message)) = cx.local.decoder.push(byte)
                        && cx
                            .local
                            .commands_out
                            .enqueue(ndo_smc_app::Command::from(&message))
                            .is_err()
                    {
                        queue_full += 1;
                    }
                }
                Err(nb::Error::WouldBlock) => break,
                // Overrun, framing, noise or parity: a byte of this frame is lost.
                Err(nb::Error::Other(_)) => cx.local.decoder.line_error(),
            }
        }
        let frames = cx.local.decoder.stats();
        cx.shared.link.lock(|link| {
            link.frames = frames;
            link.queue_full = link.queue_full.saturating_add(queue_full);
        });
    }

    /// Telemetry: the only place that logs, so logging never delays the control task
    /// (defmt-rtt with `drop-on-contention` takes no critical section).
    #[idle(local = [telemetry_out], shared = [link])]
    fn idle(mut cx: idle::Context) -> ! {
        loop {
            if let Some(t) = cx.local.telemetry_out.dequeue() {
                let link = cx.shared.link.lock(|link| *link);
                defmt::info!("{} {}", t, link);
            }
        }
    }

    /// TIM5 as a free-running 1 MHz counter over the full 32-bit range (the HAL's
    /// counters stop one short of 2³², which would break wrapping differences).
    fn microsecond_clock(tim: pac::TIM5, rcc: &mut rcc::Rcc) -> pac::TIM5 {
        use stm32f4xx_hal::rcc::{Enable, Reset};
        pac::TIM5::enable(rcc);
        pac::TIM5::reset(rcc);
        let prescaler = rcc.clocks.timclk1().raw() / 1_000_000 - 1;
        tim.psc().write(|w| w.psc().set(prescaler as u16));
        tim.arr().write(|w| w.arr().set(u32::MAX));
        // Load the prescaler now rather than at the first overflow.
        tim.egr().write(|w| w.ug().set_bit());
        tim.cr1().write(|w| w.cen().set_bit());
        tim
    }

    /// Configuration errors end here: logged, outputs never enabled, no control loop.
    fn halt_with(error: impl defmt::Format) -> ! {
        loop {
            defmt::error!("ndo-smc board not started: {}", error);
            cortex_m::asm::delay(settings::SYSCLK_HZ);
        }
    }
}
