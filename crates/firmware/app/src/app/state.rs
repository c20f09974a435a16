//! The drive's state: its construction, the retune, and what the tick's caller reads.

use ndo_smc::{Scalar, SmcState, Wheels};

use super::OpenLoopTest;
use super::{AppConfig, AppState};
use crate::Fault;
use crate::Mode;
use crate::ReferenceState;
use crate::safety::Streak;

impl<S: Scalar> AppState<S> {
    /// A disarmed drive whose encoders currently read `counts` at clock `now_us` \[µs\]
    /// (read both from the hardware just before the first tick).
    pub fn new(config: &AppConfig<S>, counts: Wheels<u16>, now_us: u32) -> Self {
        Self {
            mode: Mode::Disarmed,
            counts,
            last_now_us: now_us,
            estimator: config.encoder.reset(counts),
            applied: Wheels::splat(S::ZERO),
            w: Wheels::splat(S::ZERO),
            moved: Wheels::splat(0),
            controller: SmcState::new(&config.smc, Wheels::splat(S::ZERO)),
            reference: ReferenceState::at_rest(),
            stale_periods: Wheels::splat(0),
            direction: Wheels::splat(Streak::default()),
            off_periods: 0,
            last_duty: Wheels::splat(0.0),
            last_w: Wheels::splat(0.0),
            brake_override: false,
            link_lost: false,
            rejected_commands: 0,
            open_loop: OpenLoopTest::default(),
        }
    }

    /// Moves the state from configuration `from` to `to` (new parameters set at run
    /// time) so that the next disturbance estimate is unchanged: no bump in the torque
    /// from the swap itself. Counters, mode and reference carry over. The speed
    /// estimator keeps its state across a new bandwidth or model; a new kind,
    /// resolution or mounting restarts it at rest at the last counts (its state would
    /// mean something else), so the speed reads zero until it has caught up.
    pub fn retune(&mut self, from: &AppConfig<S>, to: &AppConfig<S>) {
        self.controller.retune(&from.smc, &to.smc, self.w);
        if !to.encoder.same_state_as(&from.encoder) {
            self.estimator = to.encoder.reset(self.counts);
        }
    }

    /// The raw encoder counters read at the last tick \[counts\].
    pub fn counts(&self) -> Wheels<u16> {
        self.counts
    }

    /// The clock at the last tick \[µs\].
    pub fn now_us(&self) -> u32 {
        self.last_now_us
    }

    /// `true` once the drive stopped after a link loss, until the host acts.
    pub fn link_lost(&self) -> bool {
        self.link_lost
    }

    /// The reference state (command age, timeout).
    pub fn reference(&self) -> &ReferenceState {
        &self.reference
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        match self.mode {
            Mode::Faulted(f) => Some(f),
            _ => None,
        }
    }

    /// The estimated wheel speeds of the last tick [rad/s], in the law's scalar: what
    /// the law read.
    pub fn speed(&self) -> Wheels<S> {
        self.w
    }

    /// The counts each wheel moved in the last period (mirrored encoders negated).
    pub fn counts_moved(&self) -> Wheels<i32> {
        self.moved
    }

    /// The velocity law's state (observer z).
    pub fn controller(&self) -> &SmcState<S> {
        &self.controller
    }

    /// References ignored: not running, or not finite (saturating count).
    pub fn rejected_commands(&self) -> u32 {
        self.rejected_commands
    }
}
