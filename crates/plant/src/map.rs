//! Region maps: which terrain region a floor position (x, y) belongs to.

use crate::error::{ConfigError, finite, join, positive, region_index};
use crate::geometry::{self, Point};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// A layout of the floor into terrain regions (indices into `TerrainConfig::regions`).
///
/// In TOML the layout is the single key of `[terrain.map]`, e.g. `[terrain.map.sectors]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum RegionMap {
    /// Equal angular sectors around a centre (the spec's default map).
    Sectors(SectorMap),
    /// A list of non-overlapping polygons; everything else is `outside`.
    Polygons(PolygonMap),
    /// A rectangular grid of cells; everything off the grid is `outside`.
    Grid(GridMap),
    /// One region everywhere.
    Uniform(UniformMap),
}

impl Default for RegionMap {
    fn default() -> Self {
        Self::Sectors(SectorMap::default())
    }
}

impl RegionMap {
    /// Index of the region at floor position (x, y) [m].
    pub fn region_at(&self, x: f64, y: f64) -> usize {
        match self {
            Self::Sectors(m) => m.region_at(x, y),
            Self::Polygons(m) => m.region_at(x, y),
            Self::Grid(m) => m.region_at(x, y),
            Self::Uniform(m) => m.region,
        }
    }

    /// Checks the layout against `regions` defined regions; `path` is the map's path.
    pub fn validate_at(&self, path: &str, regions: usize) -> Result<(), ConfigError> {
        match self {
            Self::Sectors(m) => m.validate_at(&join(path, "sectors"), regions),
            Self::Polygons(m) => m.validate_at(&join(path, "polygons"), regions),
            Self::Grid(m) => m.validate_at(&join(path, "grid"), regions),
            Self::Uniform(m) => region_index(&join(path, "uniform.region"), m.region, regions),
        }
    }
}

/// Equal sectors of the polar angle of (x − cx, y − cy), counter-clockwise from +x.
///
/// Sector i covers [start + i·2π/n, start + (i+1)·2π/n) and holds region `regions[i]`.
/// With the default (centre (2, 2), start 0, regions [0, 1, 2]) this is spec §3 exactly:
/// angle = atan2 reduced to [0, 2π), index = min(floor(angle / (2π/3)), 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SectorMap {
    /// Centre of the sectors [m].
    pub center: [f64; 2],
    /// Angle where sector 0 starts, CCW from +x [deg], in [0, 360).
    pub start_angle_deg: f64,
    /// Region index of each sector, in CCW order; the sector count is its length.
    pub regions: Vec<usize>,
}

impl Default for SectorMap {
    fn default() -> Self {
        Self {
            center: [2.0, 2.0],
            start_angle_deg: 0.0,
            regions: vec![0, 1, 2],
        }
    }
}

impl SectorMap {
    /// Angular width of one sector [rad].
    pub fn sector_width(&self) -> f64 {
        TAU / self.regions.len().max(1) as f64
    }

    /// Start angle of sector 0 [rad].
    pub fn start_angle(&self) -> f64 {
        self.start_angle_deg.to_radians()
    }

    /// Start angle of each sector, CCW from +x [rad]: the edges to draw.
    pub fn edges(&self) -> Vec<f64> {
        let width = self.sector_width();
        (0..self.regions.len())
            .map(|i| self.start_angle() + i as f64 * width)
            .collect()
    }

    /// Sector index (not region index) at (x, y) [m].
    pub fn sector_at(&self, x: f64, y: f64) -> usize {
        let n = self.regions.len().max(1);
        let mut angle = libm::atan2(y - self.center[1], x - self.center[0]) - self.start_angle();
        // atan2 ∈ (−π, π] and start ∈ [0, 2π): at most two turns to add.
        while angle < 0.0 {
            angle += TAU;
        }
        let index = libm::floor(angle / self.sector_width());
        // Rounding can put a just-below-2π angle at exactly n; NaN casts to 0.
        (index as usize).min(n - 1)
    }

    /// Region index at (x, y) [m].
    pub fn region_at(&self, x: f64, y: f64) -> usize {
        self.regions.get(self.sector_at(x, y)).copied().unwrap_or(0)
    }

    fn validate_at(&self, path: &str, regions: usize) -> Result<(), ConfigError> {
        finite(path, "center[0]", self.center[0])?;
        finite(path, "center[1]", self.center[1])?;
        finite(path, "start_angle_deg", self.start_angle_deg)?;
        if !(0.0..360.0).contains(&self.start_angle_deg) {
            return Err(ConfigError::new(
                join(path, "start_angle_deg"),
                "must be in [0, 360)",
            ));
        }
        if self.regions.is_empty() {
            return Err(ConfigError::new(
                join(path, "regions"),
                "must list at least one sector",
            ));
        }
        for (i, &r) in self.regions.iter().enumerate() {
            region_index(&format!("{}[{i}]", join(path, "regions")), r, regions)?;
        }
        Ok(())
    }
}

/// One polygonal area of the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polygon {
    /// Region index inside the polygon.
    pub region: usize,
    /// Vertices [x, y] [m] in order (either orientation), at least 3, not self-intersecting.
    pub vertices: Vec<[f64; 2]>,
}

/// Non-overlapping polygons (shared edges allowed); points in none are `outside`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonMap {
    /// Region index outside every polygon.
    pub outside: usize,
    /// The polygons.
    #[serde(default)]
    pub polygons: Vec<Polygon>,
}

impl PolygonMap {
    /// Region index at (x, y) [m]: the first polygon containing the point, else `outside`.
    pub fn region_at(&self, x: f64, y: f64) -> usize {
        self.polygons
            .iter()
            .find(|p| geometry::contains(&p.vertices, [x, y]))
            .map_or(self.outside, |p| p.region)
    }

    fn validate_at(&self, path: &str, regions: usize) -> Result<(), ConfigError> {
        region_index(&join(path, "outside"), self.outside, regions)?;
        let list = join(path, "polygons");
        for (i, polygon) in self.polygons.iter().enumerate() {
            let here = format!("{list}[{i}]");
            region_index(&join(&here, "region"), polygon.region, regions)?;
            validate_polygon(&here, &polygon.vertices)?;
        }
        for (i, a) in self.polygons.iter().enumerate() {
            for (j, b) in self.polygons.iter().enumerate().skip(i + 1) {
                if geometry::overlaps(&a.vertices, &b.vertices) {
                    return Err(ConfigError::new(
                        format!("{list}[{j}]"),
                        format!("overlaps polygon {i}"),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn validate_polygon(path: &str, vertices: &[Point]) -> Result<(), ConfigError> {
    let field = join(path, "vertices");
    if vertices.len() < 3 {
        return Err(ConfigError::new(field, "needs at least 3 vertices"));
    }
    for (k, v) in vertices.iter().enumerate() {
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(ConfigError::new(
                format!("{field}[{k}]"),
                "must be a finite number",
            ));
        }
    }
    if geometry::signed_area2(vertices) == 0.0 {
        return Err(ConfigError::new(field, "encloses no area (empty region)"));
    }
    if !geometry::is_simple(vertices) {
        return Err(ConfigError::new(
            field,
            "edges intersect (not a simple polygon)",
        ));
    }
    Ok(())
}

/// A grid of `cells[row][column]`; row 0 starts at `origin[1]`, column 0 at `origin[0]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridMap {
    /// Lower-left corner of cell (0, 0) [m].
    pub origin: [f64; 2],
    /// Cell width along x and height along y [m].
    pub cell_size: [f64; 2],
    /// Region index of each cell, one list per row (increasing y), equal lengths.
    pub cells: Vec<Vec<usize>>,
    /// Region index off the grid.
    pub outside: usize,
}

impl GridMap {
    /// Region index at (x, y) [m].
    pub fn region_at(&self, x: f64, y: f64) -> usize {
        let column = libm::floor((x - self.origin[0]) / self.cell_size[0]);
        let row = libm::floor((y - self.origin[1]) / self.cell_size[1]);
        // Negative and NaN fall through to `outside` (NaN ≥ 0 is false).
        if !(column >= 0.0 && row >= 0.0) {
            return self.outside;
        }
        self.cells
            .get(row as usize)
            .and_then(|r| r.get(column as usize))
            .copied()
            .unwrap_or(self.outside)
    }

    fn validate_at(&self, path: &str, regions: usize) -> Result<(), ConfigError> {
        finite(path, "origin[0]", self.origin[0])?;
        finite(path, "origin[1]", self.origin[1])?;
        positive(path, "cell_size[0]", self.cell_size[0])?;
        positive(path, "cell_size[1]", self.cell_size[1])?;
        region_index(&join(path, "outside"), self.outside, regions)?;
        let cells = join(path, "cells");
        let width = self.cells.first().map_or(0, Vec::len);
        if width == 0 {
            return Err(ConfigError::new(
                cells,
                "needs at least one cell (empty grid)",
            ));
        }
        for (i, row) in self.cells.iter().enumerate() {
            if row.len() != width {
                return Err(ConfigError::new(
                    format!("{cells}[{i}]"),
                    format!("has {} cells, row 0 has {width}", row.len()),
                ));
            }
            for (j, &r) in row.iter().enumerate() {
                region_index(&format!("{cells}[{i}][{j}]"), r, regions)?;
            }
        }
        Ok(())
    }
}

/// The same region everywhere (e.g. a test floor with no terrain).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformMap {
    /// The region index.
    pub region: usize,
}
