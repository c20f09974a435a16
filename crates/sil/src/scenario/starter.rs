//! `ndo-smc-sil new`: a commented starter scenario for the user's own robot and path that
//! runs as written.

use super::PathKind;
use std::fmt::Write;

/// What the starter is written for; every field has a plausible default.
#[derive(Debug, Clone, PartialEq)]
pub struct Starter {
    /// Name of the robot table (`[robots.NAME]`).
    pub name: String,
    /// Body mass \[kg\].
    pub mass: f64,
    /// Yaw inertia about the axle midpoint \[kg m²\]; `None`: a uniform box as long as it
    /// is wide, m·b²/6.
    pub yaw_inertia: Option<f64>,
    /// Wheel radius \[m\].
    pub wheel_radius: f64,
    /// Track width \[m\].
    pub track_width: f64,
    /// Torque limit per wheel \[N m\]; `None`: the paper robot's 3 N m scaled with r and,
    /// above 15 kg, with m.
    pub torque_limit: Option<f64>,
    /// The path.
    pub path: PathKind,
    /// The points of a `waypoints` path \[m\]; empty: the starter's own.
    pub waypoints: Vec<[f64; 2]>,
    /// Top (waypoints) or cruise (segments) speed \[m/s\]; `None`: the starter's own.
    pub speed: Option<f64>,
    /// Run length \[s\].
    pub duration_s: f64,
    /// Counts per wheel revolution of the encoder, after quadrature decoding; `None`: the
    /// ideal speed sensor.
    pub encoder_counts: Option<u32>,
}

impl Default for Starter {
    fn default() -> Self {
        Self {
            name: "mybot".into(),
            mass: 15.0,
            yaw_inertia: None,
            wheel_radius: 0.05,
            track_width: 0.3,
            torque_limit: None,
            path: PathKind::Lemniscate,
            waypoints: Vec::new(),
            speed: None,
            duration_s: 40.0,
            encoder_counts: None,
        }
    }
}

/// A length or coordinate as TOML writes it (always with a decimal point).
fn num(v: f64) -> String {
    toml::Value::Float(v).to_string()
}

impl Starter {
    /// The scenario text.
    pub fn toml(&self) -> String {
        let b = self.track_width;
        let yaw = self.yaw_inertia.unwrap_or(self.mass * b * b / 6.0);
        // The paper robot's 3 N m (15 kg, r = 0.05 m), scaled with the lever and, above
        // 15 kg, the weight: the terrain's viscous and noise forces do not shrink with a
        // lighter robot.
        let torque = self
            .torque_limit
            .unwrap_or(3.0 * (self.wheel_radius / 0.05) * (self.mass / 15.0).max(1.0));
        let mut t = String::new();
        let _ = writeln!(
            t,
            "# A starter scenario for `{name}` (written by `ndo-smc-sil new`). Run it with\n\
             #   ndo-smc-sil --scenario THIS_FILE --check   (or `cargo xtask sil …` in the repository)\n\
             # Units: SI (m, s, rad, N m, kg). Everything left out takes the reference\n\
             # scenario's value (docs/sil.md lists every field). Wheel index 0 = right.\n\n\
             presets = [\"{name}\"]\n\
             # f32 controllers; add \"smc_ndo_fixed\" for the Q16.16 build, \"pid_fwd\" for the\n\
             # paper's forward-tuned PI.\n\
             controllers = [\"pid\", \"smc\", \"smc_ndo\"]\n\n\
             [run]\nduration_s = {duration}   # [s]; a path that ends: its end plus 2 s at rest\nperiod_s = 0.001\n",
            name = self.name,
            duration = num(self.duration_s),
        );
        let _ = writeln!(
            t,
            "# Your robot: the controllers' nominal model. The simulated plant is this robot too,\n\
             # 10 % heavier than the model (mass_factor, inertia_factor) so that the model is\n\
             # not exact, as on a real robot.\n\
             [robots.{name}]\n\
             mass = {mass}                 # [kg]\n\
             yaw_inertia = {yaw:.6}        # [kg m²] about the axle midpoint\n\
             wheel_radius = {r}            # [m]\n\
             track_width = {b}             # [m]\n\
             wheel_inertia = {iw:.6}       # [kg m²] motor + gearbox + wheel, per wheel\n\
             viscous_friction = 0.005      # [N m s/rad] per wheel\n\
             torque_limit = {torque:.3}    # [N m] per wheel\n\
             mass_factor = 1.1\n\
             inertia_factor = 1.1\n",
            name = self.name,
            mass = self.mass,
            r = self.wheel_radius,
            // The paper robot's reflected inertia, scaled with mass and r².
            iw = 0.0075 * (self.mass / 15.0) * (self.wheel_radius / 0.05).powi(2),
        );
        t.push_str("# The path (docs/sil.md, Reference paths). The robot starts on it, at rest.\n");
        let reference: String = match self.path {
            PathKind::Circle => {
                "[reference]\nkind = \"circle\"\ncenter = [2.0, 2.0]\nradius = 1.5          # [m]\nangular_rate = 0.3    # [rad/s]; negative: clockwise\n"
                .into()
            }
            PathKind::Lemniscate => {
                "[reference]\nkind = \"lemniscate\"\ncenter = [2.0, 2.0]\nsize = 1.5            # half-width a [m]\nrate = 0.2            # [rad/s]: one figure-eight every 31 s\n"
                .into()
            }
            PathKind::Segments => {
                let speed = num(self.speed.unwrap_or(0.4));
                format!("[reference]\nkind = \"segments\"\nstart = [0.5, 0.5, 0.0]   # x, y [m], heading [rad]\nspeed = {speed}               # cruise [m/s]; ω jumps by speed/radius at a line–arc joint\naccel = 0.3               # [m/s²]\nsegments = [\n  {{ line = 3.0 }},\n  {{ radius = 1.5, angle = 3.14159 }},\n  {{ line = 3.0 }},\n  {{ radius = 1.5, angle = 3.14159 }},\n]\n")
            }
            PathKind::Waypoints => {
                let points = if self.waypoints.is_empty() {
                    vec![[0.5, 0.5], [2.0, 1.0], [3.5, 2.5], [2.0, 3.5], [0.5, 2.5]]
                } else {
                    self.waypoints.clone()
                };
                let points: Vec<String> = points
                    .iter()
                    .map(|p| format!("[{}, {}]", num(p[0]), num(p[1])))
                    .collect();
                let speed = num(self.speed.unwrap_or(0.5));
                format!("[reference]\nkind = \"waypoints\"\npoints = [{}]\nspeed = {speed}           # top speed [m/s]\naccel = 0.5           # [m/s²]\nlateral_accel = 0.5   # v²·κ [m/s²]\n", points.join(", "))
            }
            PathKind::Csv => {
                "[reference]\nkind = \"csv\"\nfile = \"path.csv\"    # t, x, y, theta, v, omega [, v_dot, omega_dot]; next to this file\n"
                .into()
            }
        };
        t.push_str(&reference);
        if let Some(counts) = self.encoder_counts {
            let _ = write!(
                t,
                "\n# The encoder on each wheel: every controller reads the speed estimator on its\n\
                 # counts (docs/sil.md, Sensors). Counts per wheel revolution after quadrature\n\
                 # decoding: 4 × lines × gear ratio when it sits on the motor shaft.\n\
                 [plant.sensor.encoder]\ncounts_per_rev = {counts}\n\n\
                 # Left out, the recommended estimator: kind = \"observer\", bandwidth from the\n\
                 # resolution (docs/design.md, Speed from encoder counts).\n\
                 # [speed_estimator]\n# kind = \"observer\"   # \"difference\" | \"pll\" | \"observer\"\n\
                 # bandwidth = 100.0    # [rad/s]\n"
            );
        }
        t.push_str(
            "\n# Your pass criteria, enforced by --check (metrics as in metrics.json, SI units).\n\
             [[criteria]]\nname = \"tracks\"\nmetric = \"dev_max\"\ncontroller = \"smc_ndo\"\nmax = 0.02   # 20 mm after the first 5 s\n\n\
             [[criteria]]\nname = \"rarely_saturated\"\nmetric = \"sat_frac\"\ncontroller = \"smc_ndo\"\nmax = 0.001   # at the torque limit in at most 0.1 % of the periods\n\n\
             # Sections you may add (docs/sil.md): [smc], [smc_ndo], [pid] gains; [plant] terrain,\n\
             # sensors and motor; [[faults]]; [soak]; [studies]; [[known_deviations]].\n",
        );
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn every_path_kind_but_csv_parses_as_written() {
        for path in [
            PathKind::Circle,
            PathKind::Lemniscate,
            PathKind::Segments,
            PathKind::Waypoints,
        ] {
            let s = Starter {
                path,
                mass: 40.0,
                wheel_radius: 0.08,
                track_width: 0.4,
                ..Starter::default()
            };
            let scenario = Scenario::from_toml_str(&s.toml())
                .unwrap_or_else(|e| panic!("{path:?}: {e}\n{}", s.toml()));
            assert_eq!(scenario.reference.kind, path);
            assert_eq!(scenario.robots["mybot"].mass, 40.0);
            assert_eq!(scenario.criteria.len(), 2);
            assert!(scenario.soak.is_none() && scenario.faults.is_empty());
            assert!(scenario.estimator().is_none());
        }
    }

    #[test]
    fn an_encoder_is_written_with_the_recommended_estimator() {
        let s = Starter {
            encoder_counts: Some(1440),
            ..Starter::default()
        };
        let scenario = Scenario::from_toml_str(&s.toml()).unwrap();
        let e = scenario.estimator().expect("an encoder is fitted");
        assert_eq!(e.counts_per_rev, 1440);
        assert_eq!(e.kind, ndo_smc::EstimatorKind::Observer);
        assert_eq!(e, ndo_smc::EstimatorParams::recommended(1440, 1e-3));
    }
}
