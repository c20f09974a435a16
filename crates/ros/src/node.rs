//! The node's loop: `/cmd_vel` → limits → wheel speeds → the board; the board's
//! telemetry → wheel angles → `/odom`, `/tf`, `/joint_states`, `/diagnostics`.
//!
//! One thread. It sleeps in `mio`'s poll on the two subscriptions until the next
//! deadline (publish, command resend, diagnostics) or 1 ms, whichever comes first, so a
//! `/cmd_vel` reaches the board as soon as it is taken. Publishing runs on a fixed
//! schedule (`t₀ + k / rate`), so its rate does not drift with the loop's work.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use ndo_smc_host::HostError;
use ndo_smc_host::angles::{EncoderScale, WheelAngles};
use ndo_smc_host::kinematics::Geometry;
use ndo_smc_host::protocol::Telemetry;
use ros2_client::builtin_interfaces::Time;
use rustdds::mio1::{Events, Interest, Poll, Token};

use crate::backend::{Board, BoardGeometry};
use crate::latency::{Latency, Summary};
use crate::limits::{AxisLimits, Limiter, Twist2};
use crate::messages::{self, LinkReport};
use crate::odometry::WheelOdometry;
use crate::params::NodeParams;
use crate::topics::{CmdVel, Topics};

const CMD_VEL: Token = Token(1);
const ARM: Token = Token(2);
/// Longest sleep: the board's telemetry is read at least this often.
const MAX_SLEEP: Duration = Duration::from_millis(1);

/// Why the loop stopped.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// The board's link.
    #[error("board: {0}")]
    Board(#[from] HostError),
    /// The poll.
    #[error("poll: {0}")]
    Poll(#[from] std::io::Error),
}

/// What the run measured.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunReport {
    /// cmd_vel → command latency.
    pub latency: Option<Summary>,
    /// `/odom` messages published.
    pub odom_published: u64,
    /// Time from the first to the last `/odom` \[s\].
    pub odom_span_s: f64,
}

impl RunReport {
    /// The measured `/odom` rate \[Hz\].
    pub fn odom_rate_hz(&self) -> Option<f64> {
        #[allow(clippy::cast_precision_loss)] // a count of messages
        (self.odom_published > 1 && self.odom_span_s > 0.0)
            .then(|| (self.odom_published - 1) as f64 / self.odom_span_s)
    }
}

/// A fixed schedule `start + k · period`; a deadline missed by more than a period is
/// skipped rather than caught up.
struct Schedule {
    next: Instant,
    period: Duration,
}

impl Schedule {
    /// At `rate_hz` (checked > 0 by the parameters; a rate too low for a `Duration`
    /// is once a day).
    fn new(start: Instant, rate_hz: f64) -> Self {
        Self {
            next: start,
            period: Duration::try_from_secs_f64(1.0 / rate_hz)
                .unwrap_or(Duration::from_secs(86_400)),
        }
    }

    fn due(&mut self, now: Instant) -> bool {
        if now < self.next {
            return false;
        }
        self.next += self.period;
        if self.next + self.period < now {
            self.next = now + self.period;
        }
        true
    }
}

/// The node's state between loop turns.
pub struct Driver {
    params: NodeParams,
    odometry: WheelOdometry,
    angles: WheelAngles,
    limiter: Limiter,
    latency: Latency,
    start: Instant,
    last_telemetry: Option<Telemetry>,
    telemetry_count: u64,
    hardware_id: String,
}

impl Driver {
    /// For `board`'s geometry (or `geometry`, if the parameters gave a robot).
    pub fn new(
        params: NodeParams,
        board: &BoardGeometry,
        geometry: Option<Geometry>,
        hardware_id: String,
    ) -> Self {
        let geometry = geometry.unwrap_or(Geometry {
            wheel_radius: f64::from(board.robot.wheel_radius),
            track_width: f64::from(board.robot.track_width),
        });
        let scale = EncoderScale::new(board.counts_per_rev, board.encoder_invert);
        let limiter = Limiter::new(
            AxisLimits {
                velocity: params.max_linear_velocity,
                acceleration: params.max_linear_acceleration,
            },
            AxisLimits {
                velocity: params.max_angular_velocity,
                acceleration: params.max_angular_acceleration,
            },
            params.cmd_vel_timeout_s,
        );
        Self {
            params,
            odometry: WheelOdometry::new(geometry),
            angles: WheelAngles::new(scale),
            limiter,
            latency: Latency::default(),
            start: Instant::now(),
            last_telemetry: None,
            telemetry_count: 0,
            hardware_id,
        }
    }

    fn clock(&self, now: Instant) -> f64 {
        now.duration_since(self.start).as_secs_f64()
    }

    /// One limiter step to `now` and the wheel command it gives.
    fn command(&mut self, board: &mut Board, now: Instant) -> Result<(), HostError> {
        let t = self.clock(now);
        let c = self.limiter.step(t);
        let rate = self.limiter.rate();
        let w = self.odometry.wheels(c.v, c.omega);
        let w_dot = self.odometry.wheels(rate.v, rate.omega);
        #[allow(clippy::cast_possible_truncation)] // the board's references are f32
        board
            .client
            .write(w.map(|x| x as f32), w_dot.map(|x| x as f32))
    }

    /// Runs until `run_for` has passed (or forever), or `stop` is set; arms the drive
    /// first if `arm` (here, right before the first command: an armed board that hears
    /// nothing for its command timeout stops).
    ///
    /// # Errors
    /// [`NodeError`]: the board's link failed, or the poll did.
    pub fn run(
        &mut self,
        board: &mut Board,
        topics: &mut Topics,
        arm: bool,
        run_for: Option<Duration>,
        stop: &Arc<AtomicBool>,
    ) -> Result<RunReport, NodeError> {
        let mut poll = Poll::new()?;
        match &mut topics.cmd_vel {
            CmdVel::Plain(s) => poll.registry().register(s, CMD_VEL, Interest::READABLE)?,
            CmdVel::Stamped(s) => poll.registry().register(s, CMD_VEL, Interest::READABLE)?,
        }
        poll.registry()
            .register(&mut topics.arm, ARM, Interest::READABLE)?;
        let mut events = Events::with_capacity(8);

        if arm {
            board.client.arm()?;
            self.command(board, Instant::now())?;
        }
        let start = Instant::now();
        let mut publish = Schedule::new(start, self.params.publish_rate_hz);
        let mut resend = Schedule::new(start, self.params.command_rate_hz);
        let mut diagnose = Schedule::new(start, self.params.diagnostics_rate_hz);
        let mut report = RunReport::default();
        let mut first_odom: Option<Instant> = None;
        let mut telemetry_at_diag = 0_u64;
        let mut last_diag = start;

        loop {
            let now = Instant::now();
            if stop.load(Ordering::Relaxed)
                || run_for.is_some_and(|d| now.duration_since(start) >= d)
            {
                break;
            }
            let wake = publish.next.min(resend.next).min(diagnose.next);
            match poll.poll(
                &mut events,
                Some(wake.saturating_duration_since(now).min(MAX_SLEEP)),
            ) {
                // A signal (the stop request itself, usually): look at the flag again.
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                other => other?,
            }

            // Commands first: the latency counts from here.
            let taken = self.take_cmd_vel(topics);
            if let Some(received) = taken {
                self.command(board, Instant::now())?;
                self.latency.record(received.elapsed());
            }
            self.take_arm(board, topics)?;

            board.client.read()?;
            for t in board.client.take_telemetry() {
                if self
                    .last_telemetry
                    .is_none_or(|l| l.state != t.state || l.faults != t.faults)
                {
                    eprintln!(
                        "drive {:?}, faults {}",
                        t.state,
                        messages::fault_names(t.faults)
                    );
                }
                let angles = self.angles.update(&t);
                self.odometry.update(angles);
                self.last_telemetry = Some(t);
                self.telemetry_count += 1;
            }

            let now = Instant::now();
            if resend.due(now) && taken.is_none() {
                self.command(board, now)?;
            }
            if publish.due(now) && self.publish(topics) {
                report.odom_published += 1;
                let first = *first_odom.get_or_insert(now);
                report.odom_span_s = now.duration_since(first).as_secs_f64();
            }
            if diagnose.due(now) {
                let span = now.duration_since(last_diag).as_secs_f64();
                #[allow(clippy::cast_precision_loss)] // a count of samples
                let rate = (self.telemetry_count - telemetry_at_diag) as f64 / span.max(1e-9);
                telemetry_at_diag = self.telemetry_count;
                last_diag = now;
                self.diagnose(board, topics, rate, now);
            }
        }
        report.latency = self.latency.summary();
        Ok(report)
    }

    /// Takes every waiting `/cmd_vel`; the instant the first was taken, if any.
    fn take_cmd_vel(&mut self, topics: &Topics) -> Option<Instant> {
        let mut first = None;
        loop {
            let twist = match &topics.cmd_vel {
                CmdVel::Plain(s) => s.take().ok().flatten().map(|(m, _)| m),
                CmdVel::Stamped(s) => s.take().ok().flatten().map(|(m, _)| m.twist),
            };
            let Some(twist) = twist else {
                return first;
            };
            let at = *first.get_or_insert_with(Instant::now);
            self.limiter.set_target(
                Twist2 {
                    v: twist.linear.x,
                    omega: twist.angular.z,
                },
                self.clock(at),
            );
        }
    }

    fn take_arm(&mut self, board: &mut Board, topics: &Topics) -> Result<(), HostError> {
        while let Ok(Some((m, _))) = topics.arm.take() {
            if !m.data {
                board.client.disarm()?;
                eprintln!("disarmed over ROS");
            } else if self.params.allow_arming {
                // A refusal (a fault still latched) is reported, not fatal.
                match board.client.arm() {
                    Ok(()) => eprintln!("armed over ROS"),
                    Err(HostError::Rejected { reason, .. }) => {
                        eprintln!("arm over ROS refused by the board: {reason:?}");
                    }
                    Err(e) => return Err(e),
                }
            } else {
                eprintln!("arm over ROS ignored: the node's allow_arming is false");
            }
        }
        Ok(())
    }

    /// Publishes the odometry, transform and joint states; `false` before the first
    /// telemetry sample (nothing to say yet).
    fn publish(&mut self, topics: &Topics) -> bool {
        let Some(t) = self.last_telemetry else {
            return false;
        };
        let stamp = Time::now();
        let pose = self.odometry.pose();
        let twist = self.odometry.twist(t.w.map(f64::from));
        // A full send window is the subscriber's problem, not the loop's: logged, dropped.
        if let Err(e) = topics
            .odom
            .publish(messages::odometry(&self.params, stamp, pose, twist))
        {
            eprintln!("/odom: {e:?}");
        }
        if let Some(tf) = &topics.tf
            && let Err(e) = tf.publish(messages::transform(&self.params, stamp, pose))
        {
            eprintln!("/tf: {e:?}");
        }
        let joints = messages::joints(&self.params, stamp, self.angles.angles(), &t);
        if let Err(e) = topics.joint_states.publish(joints) {
            eprintln!("/joint_states: {e:?}");
        }
        true
    }

    fn diagnose(&self, board: &Board, topics: &Topics, telemetry_rate_hz: f64, now: Instant) {
        let c = board.client.counters();
        let report = LinkReport {
            hardware_id: self.hardware_id.clone(),
            telemetry_rate_hz,
            host_dropped: c.dropped,
            references_refused: c.references_refused,
            latency_us: self.latency.summary().map(|s| (s.median_us, s.p99_us)),
            cmd_vel_timed_out: self.limiter.timed_out(self.clock(now)),
        };
        let msg = messages::diagnostics(Time::now(), self.last_telemetry.as_ref(), &report);
        if let Err(e) = topics.diagnostics.publish(msg) {
            eprintln!("/diagnostics: {e:?}");
        }
    }
}
