//! SysTick under `-icount shift=0`, for comparison with the plugin: how many
//! instructions one SysTick tick spans on each board.

use crate::board::{self, Board};
use std::path::Path;

/// Runs the SysTick timing of the `nop` blocks and prints its resolution.
pub fn run(board: Board, image: &Path) -> Result<(), String> {
    let run = board::run(board, image, &["systick"], None).map_err(|e| e.to_string())?;
    if !run.success {
        return Err(format!(
            "systick image failed on {board}:\n{}{}",
            run.stdout, run.stderr
        ));
    }
    let samples: Vec<(u32, u32)> = run.stdout.lines().filter_map(parse).collect();
    let mean_ticks = |n: u32| {
        let v: Vec<f64> = samples
            .iter()
            .filter(|s| s.0 == n)
            .map(|s| f64::from(s.1))
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let largest = samples
        .iter()
        .map(|s| s.0)
        .max()
        .ok_or("no systick samples printed")?;
    let (Some(big), Some(zero)) = (mean_ticks(largest), mean_ticks(0)) else {
        return Err("systick samples incomplete".into());
    };
    if big <= zero {
        return Err(format!("SysTick does not advance on {board}"));
    }
    for n in samples
        .iter()
        .map(|s| s.0)
        .collect::<std::collections::BTreeSet<_>>()
    {
        let ticks: Vec<u32> = samples.iter().filter(|s| s.0 == n).map(|s| s.1).collect();
        println!("systick on {board}: {n:>5} nops -> ticks {ticks:?}");
    }
    println!(
        "systick on {board}: {:.1} instructions per tick (-icount shift=0)",
        f64::from(largest) / (big - zero)
    );
    Ok(())
}

fn parse(line: &str) -> Option<(u32, u32)> {
    let rest = line.strip_prefix("systick nops=")?;
    let (n, t) = rest.split_once(" ticks=")?;
    Some((n.parse().ok()?, t.trim().parse().ok()?))
}
