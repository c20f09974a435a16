//! `commission`: the polarity test of `ndo_smc_host::commission`, printed as it goes,
//! stopped by Ctrl-C with the bridges safe.

use ndo_smc_host::commission::{self, Fit, Options, Relative, Wheel, WheelResult, side_name};
use ndo_smc_host::{Client, Transport};

use crate::drive::interrupt_flag;
use crate::exit::Failure;

/// `--wheel`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WheelArg {
    /// The right wheel only.
    Right,
    /// The left wheel only.
    Left,
    /// Both, right first.
    Both,
}

impl From<WheelArg> for Wheel {
    fn from(w: WheelArg) -> Self {
        match w {
            WheelArg::Right => Wheel::Right,
            WheelArg::Left => Wheel::Left,
            WheelArg::Both => Wheel::Both,
        }
    }
}

/// Runs the test and prints what it found and wrote.
///
/// # Errors
/// [`Failure::Commission`] with the reason (a wheel that did not move, a fault, the
/// speed limit, Ctrl-C, the link).
pub fn run<T: Transport>(client: &mut Client<T>, options: &Options) -> Result<(), Failure> {
    let stop = interrupt_flag();
    let outcome =
        commission::commission(client, options, stop, print_wheel).map_err(Failure::Commission)?;
    match outcome.relative {
        Relative::Agree => println!("both motors move the robot the same way"),
        Relative::Opposite => println!(
            "the motors moved the robot opposite ways: flipped the left wheel's motor.invert \
             and encoder.invert (if the robot now drives backwards, flip both wheels' pairs)"
        ),
        Relative::Unknown => println!(
            "not checked whether both motors move the robot the same way (one wheel tested, \
             or the other wheel did not follow: on blocks?)"
        ),
    }
    println!(
        "motor.invert = {:?}, encoder.invert = {:?}, polarity {}",
        outcome.motor_invert,
        outcome.encoder_invert,
        if outcome.confirmed {
            "confirmed"
        } else {
            "not confirmed (test the other wheel too)"
        }
    );
    match outcome.saved {
        Some(generation) => println!("saved (generation {generation})"),
        None => println!("not saved (--no-save): lost at the board's next restart"),
    }
    Ok(())
}

fn print_wheel(r: &WheelResult) {
    let Fit {
        inertia,
        damping,
        viscous_friction,
        samples,
    } = r.fit;
    println!(
        "{} wheel: {} counts forwards for positive torque{}; J ≈ {inertia:.3} kg m², \
         b ≈ {damping:.3} N m s/rad (viscous friction ≈ {viscous_friction:.3} after the \
         motor's back-EMF), from {samples} samples",
        side_name(r.index),
        r.forward_counts,
        if r.flipped {
            ", reversed: encoder.invert flipped"
        } else {
            ""
        }
    );
}
