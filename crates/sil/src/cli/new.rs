//! `ndo-smc-sil new` arguments: the robot and path of a starter scenario.

use crate::scenario::PathKind;
use std::path::PathBuf;

/// `ndo-smc-sil new`'s arguments (SI units).
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct NewArgs {
    /// The scenario file to write (refused if it exists, unless --force).
    #[arg(long, value_name = "FILE", default_value = "scenario.toml")]
    pub out: PathBuf,
    /// Overwrite the file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Name of the robot (its `[robots.NAME]` table).
    #[arg(long, default_value = "mybot")]
    pub name: String,
    /// Body mass [kg].
    #[arg(long, default_value_t = 15.0, value_parser = positive, allow_negative_numbers = true)]
    pub mass: f64,
    /// Yaw inertia about the axle midpoint [kg m²] (default m·b²/6).
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub yaw_inertia: Option<f64>,
    /// Wheel radius [m].
    #[arg(long, default_value_t = 0.05, value_parser = positive, allow_negative_numbers = true)]
    pub wheel_radius: f64,
    /// Track width [m].
    #[arg(long, default_value_t = 0.3, value_parser = positive, allow_negative_numbers = true)]
    pub track_width: f64,
    /// Torque limit per wheel [N m] (default: the paper robot's 3 N m scaled with the radius and, above 15 kg, the mass).
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub torque_limit: Option<f64>,
    /// The path (default lemniscate; waypoints with --waypoints).
    #[arg(long, value_enum)]
    pub path: Option<PathKind>,
    /// The points of a `waypoints` path [m], each X,Y, e.g. --waypoints 0,0 2,0 2,1.5 0,1.5
    /// (a negative coordinate: one quoted list, --waypoints='-1,0 2,0 2,1.5').
    #[arg(long, value_name = "X,Y", num_args = 1.., value_parser = points, allow_negative_numbers = true)]
    pub waypoints: Vec<Points>,
    /// Top (waypoints) or cruise (segments) speed [m/s].
    #[arg(long, value_name = "M_S", value_parser = positive, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// An encoder of N counts per wheel revolution after quadrature decoding (4 × lines ×
    /// gear ratio on a motor shaft); left out, the ideal speed sensor.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub encoder_counts: Option<u32>,
}

/// A finite number > 0.
fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a finite number > 0")),
    }
}

/// Points X,Y \[m\] from one `--waypoints` value (one point, or several separated by
/// spaces or `;`).
#[derive(Debug, Clone, PartialEq)]
pub struct Points(pub Vec<[f64; 2]>);

/// `X,Y` in metres, several separated by spaces or `;`.
fn points(s: &str) -> Result<Points, String> {
    let mut out = Vec::new();
    for p in s
        .split(|c: char| c == ';' || c.is_whitespace())
        .filter(|p| !p.is_empty())
    {
        let bad = || format!("`{p}` is not X,Y in metres (two finite numbers, e.g. 2,1.5)");
        let (x, y) = p.split_once(',').ok_or_else(bad)?;
        let parse = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        out.push([parse(x).ok_or_else(bad)?, parse(y).ok_or_else(bad)?]);
    }
    if out.is_empty() {
        return Err("expected points X,Y".into());
    }
    Ok(Points(out))
}
