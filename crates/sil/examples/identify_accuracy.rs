//! The accuracy table of `ndo-smc-sil identify` (docs/identify.md): drawn robots, each on
//! a flat floor and on the reference floor's rough terrain, without and with wheel-speed
//! noise σ = 0.005 rad/s, SMC-NDO tracking the 60 s excitation.
//!
//! `cargo run --release -p ndo-smc-sil --example identify_accuracy [ROBOTS [DURATION_S [LOG_EVERY]]]`
//! (default 20 robots, 60 s, every control period in the log; LOG_EVERY = 20 keeps every
//! 20th period, the board's default 50 Hz telemetry at 1 kHz).

use ndo_smc_sil::identify::accuracy::{Case, Floor, run_case, table};
use rayon::prelude::*;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let robots: u64 = match args.next().map(|a| a.parse()) {
        None => 20,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("ROBOTS: expected a count > 0");
            return ExitCode::FAILURE;
        }
    };
    let duration_s: f64 = match args.next().map(|a| a.parse()) {
        None => 60.0,
        Some(Ok(d)) => d,
        Some(Err(_)) => {
            eprintln!("DURATION_S: expected seconds");
            return ExitCode::FAILURE;
        }
    };
    let log_every: usize = match args.next().map(|a| a.parse()) {
        None => 1,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("LOG_EVERY: expected a count > 0");
            return ExitCode::FAILURE;
        }
    };
    let cases: Vec<Case> = (1..=robots)
        .flat_map(|robot_seed| {
            [Floor::Flat, Floor::Rough]
                .into_iter()
                .flat_map(move |floor| {
                    [0.0, 0.005].into_iter().map(move |speed_noise| Case {
                        robot_seed,
                        floor,
                        speed_noise,
                        duration_s,
                        log_every,
                    })
                })
        })
        .collect();
    let results: Result<Vec<_>, _> = cases
        .par_iter()
        .map(|c| run_case(c).map(|r| (c.clone(), r)))
        .collect();
    let results = match results {
        Ok(r) => r,
        Err(e) => {
            eprintln!("identify_accuracy: {e}");
            return ExitCode::FAILURE;
        }
    };
    print!("{}", table(&results));
    println!();
    println!(
        "| floor | σ_w [rad/s] | max abs m error | max abs I error | max abs b_w error | mean b_w error | mean residual RMS / torque limit |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for floor in [Floor::Flat, Floor::Rough] {
        for noise in [0.0, 0.005] {
            let sel: Vec<_> = results
                .iter()
                .filter(|(c, _)| c.floor == floor && c.speed_noise == noise)
                .map(|(_, r)| r)
                .collect();
            let max = |f: &dyn Fn(&&ndo_smc_sil::identify::accuracy::CaseResult) -> f64| {
                sel.iter().map(|r| f(r).abs()).fold(0.0, f64::max)
            };
            #[allow(clippy::cast_precision_loss)]
            let mean_b = sel.iter().map(|r| r.viscous_error).sum::<f64>() / sel.len() as f64;
            #[allow(clippy::cast_precision_loss)]
            let mean_res = sel.iter().map(|r| r.residual_share).sum::<f64>() / sel.len() as f64;
            println!(
                "| {} | {} | {:.2} % | {:.2} % | {:.1} % | {:+.1} % | {:.2} % |",
                floor.name(),
                noise,
                100.0 * max(&|r| r.mass_error),
                100.0 * max(&|r| r.yaw_inertia_error),
                100.0 * max(&|r| r.viscous_error),
                100.0 * mean_b,
                100.0 * mean_res
            );
        }
    }
    ExitCode::SUCCESS
}
