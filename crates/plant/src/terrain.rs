//! Terrain: per-region rolling resistance and random contact force, and the floor map.

use crate::error::{ConfigError, join, non_negative};
use crate::map::RegionMap;
use serde::{Deserialize, Serialize};

/// Speed that smooths the Coulomb term, tanh(v / 0.01 m/s) (spec §3) [m/s].
pub const COULOMB_SMOOTHING_SPEED: f64 = 0.01;

/// Gravitational acceleration used for the normal load [m/s²] (spec §3).
pub const GRAVITY: f64 = 9.81;

/// One kind of floor: F_i = μ_rr·N·tanh(v_i/0.01) + c_v·v_i + σ_f·n_i(t) per wheel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainRegion {
    /// Name for reports, unique within the terrain.
    pub name: String,
    /// Rolling-resistance coefficient μ_rr [-].
    pub mu_rr: f64,
    /// Viscous contact coefficient c_v [N s/m].
    pub c_v: f64,
    /// Standard deviation σ_f of the random contact force [N].
    pub sigma_f: f64,
}

impl TerrainRegion {
    fn new(name: &str, mu_rr: f64, c_v: f64, sigma_f: f64) -> Self {
        Self {
            name: name.to_owned(),
            mu_rr,
            c_v,
            sigma_f,
        }
    }

    /// A region with no resistance and no noise.
    pub fn frictionless(name: &str) -> Self {
        Self::new(name, 0.0, 0.0, 0.0)
    }
}

/// The terrain regions and the map that places them on the floor.
///
/// Default: the spec's three sectors around (2, 2) — very rough [0°, 120°),
/// slightly rough [120°, 240°), flat [240°, 360°).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TerrainConfig {
    /// The regions, referred to by index from the map.
    pub regions: Vec<TerrainRegion>,
    /// Which region each floor position belongs to.
    pub map: RegionMap,
}

impl Default for TerrainConfig {
    fn default() -> Self {
        Self {
            regions: vec![
                TerrainRegion::new("very rough", 0.08, 1.0, 12.0),
                TerrainRegion::new("slightly rough", 0.04, 0.5, 4.0),
                TerrainRegion::new("flat", 0.015, 0.2, 0.5),
            ],
            map: RegionMap::default(),
        }
    }
}

impl TerrainConfig {
    /// A floor with no terrain forces at all (one frictionless region everywhere).
    pub fn none() -> Self {
        Self {
            regions: vec![TerrainRegion::frictionless("none")],
            map: RegionMap::Uniform(crate::map::UniformMap { region: 0 }),
        }
    }

    /// Region names, in index order.
    pub fn region_names(&self) -> Vec<&str> {
        self.regions.iter().map(|r| r.name.as_str()).collect()
    }

    /// Index of the region at floor position (x, y) [m].
    pub fn region_at(&self, x: f64, y: f64) -> usize {
        self.map.region_at(x, y)
    }

    /// Checks regions and map; `path` is the table's own path (e.g. `terrain`).
    pub fn validate_at(&self, path: &str) -> Result<(), ConfigError> {
        let list = join(path, "regions");
        if self.regions.is_empty() {
            return Err(ConfigError::new(list, "must define at least one region"));
        }
        for (i, region) in self.regions.iter().enumerate() {
            let here = format!("{list}[{i}]");
            if region.name.trim().is_empty() {
                return Err(ConfigError::new(join(&here, "name"), "must not be empty"));
            }
            if self.regions[..i].iter().any(|r| r.name == region.name) {
                return Err(ConfigError::new(
                    join(&here, "name"),
                    format!("duplicate region name {:?}", region.name),
                ));
            }
            non_negative(&here, "mu_rr", region.mu_rr)?;
            non_negative(&here, "c_v", region.c_v)?;
            non_negative(&here, "sigma_f", region.sigma_f)?;
        }
        self.map.validate_at(&join(path, "map"), self.regions.len())
    }
}
