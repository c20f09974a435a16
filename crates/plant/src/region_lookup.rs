//! The region under the robot, once per period: a sector map's sector found by which
//! side of each edge the point lies on (two products per edge) instead of its polar angle,
//! whenever that side is certain, and by [`SectorMap::sector_at`] itself otherwise, so
//! the index is always `sector_at`'s.

use crate::map::{RegionMap, SectorMap};

/// Most sectors the side test is used for (it costs one cross product per edge).
const MAX_SIDE_TESTED: usize = 8;

/// |cross| / (|dx| + |dy|) a side must exceed to be certain [-]: the sine of the angle to
/// the edge. `sector_at`'s angle and the edges' directions are within ~10⁻¹⁴ rad of exact,
/// so a point this far from every edge is in the same sector either way.
const SIDE_MARGIN: f64 = 1e-9;

/// A region map with what makes its look-ups fast computed once.
#[derive(Debug, Clone)]
pub(crate) struct RegionLookup {
    map: RegionMap,
    /// A sector map's edge directions (cos, sin of each sector's start), when tested by
    /// side: 2 to [`MAX_SIDE_TESTED`] sectors, each at most π wide.
    edges: Vec<[f64; 2]>,
}

impl RegionLookup {
    pub(crate) fn new(map: &RegionMap) -> Self {
        let edges = match map {
            RegionMap::Sectors(m) if (2..=MAX_SIDE_TESTED).contains(&m.regions.len()) => m
                .edges()
                .into_iter()
                .map(|a| {
                    let (sin, cos) = libm::sincos(a);
                    [cos, sin]
                })
                .collect(),
            _ => Vec::new(),
        };
        Self {
            map: map.clone(),
            edges,
        }
    }

    /// The region index at (x, y) [m]: that of [`RegionMap::region_at`].
    pub(crate) fn region_at(&self, x: f64, y: f64) -> usize {
        match &self.map {
            RegionMap::Sectors(m) => {
                let sector = self
                    .sector_by_side(m, x, y)
                    .unwrap_or_else(|| m.sector_at(x, y));
                m.regions.get(sector).copied().unwrap_or(0)
            }
            map => map.region_at(x, y),
        }
    }

    /// The sector between the edge the point is left of and the next one it is right of,
    /// when every side is certain; `None` (the angle decides) near an edge, at the centre,
    /// for a non-finite point or a map not tested by side.
    fn sector_by_side(&self, m: &SectorMap, x: f64, y: f64) -> Option<usize> {
        let n = self.edges.len();
        if n == 0 {
            return None;
        }
        let dx = x - m.center[0];
        let dy = y - m.center[1];
        let margin = SIDE_MARGIN * (dx.abs() + dy.abs());
        // Left of edge i (CCW of it) and right of edge i + 1: sector i (each ≤ π wide).
        let left_of = |i: usize| -> Option<bool> {
            let [cos, sin] = *self.edges.get(i % n)?;
            let cross = cos * dy - sin * dx;
            if cross > margin {
                Some(true)
            } else if cross < -margin {
                Some(false)
            } else {
                None
            }
        };
        let mut left = left_of(0)?;
        for i in 0..n {
            let next = left_of(i + 1)?;
            if left && !next {
                return Some(i);
            }
            left = next;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::SplitMix64;

    fn sectors(center: [f64; 2], start_angle_deg: f64, n: usize) -> SectorMap {
        SectorMap {
            center,
            start_angle_deg,
            regions: (0..n).map(|i| (i * 7 + 3) % 5).collect(),
        }
    }

    #[test]
    fn the_side_test_gives_the_angles_sector_everywhere_and_near_every_edge() {
        let mut rng = SplitMix64::new(7);
        let mut by_side = 0;
        for (n, start) in [(3, 0.0), (2, 90.0), (4, 10.0), (5, 359.5), (8, 180.0)] {
            let m = sectors([2.0, -1.0], start, n);
            let lookup = RegionLookup::new(&RegionMap::Sectors(m.clone()));
            let mut check = |x: f64, y: f64| {
                let want = m.region_at(x, y);
                assert_eq!(lookup.region_at(x, y), want, "n = {n}, at ({x}, {y})");
                by_side += usize::from(lookup.sector_by_side(&m, x, y).is_some());
            };
            for _ in 0..20_000 {
                let r = 10.0 * rng.uniform();
                let a = std::f64::consts::TAU * rng.uniform();
                check(2.0 + r * libm::cos(a), -1.0 + r * libm::sin(a));
            }
            // On and a hair either side of every edge, near and far from the centre.
            for edge in m.edges() {
                for r in [1e-300, 1e-9, 1.0, 1e6] {
                    for da in [0.0, 1e-16, -1e-16, 1e-12, -1e-12, 1e-8, -1e-8] {
                        let a = edge + da;
                        check(2.0 + r * libm::cos(a), -1.0 + r * libm::sin(a));
                    }
                }
            }
            check(2.0, -1.0);
            check(f64::NAN, 0.0);
            check(f64::INFINITY, 3.0);
        }
        assert!(
            by_side > 90_000,
            "the side test decides almost every point: {by_side}"
        );
    }

    #[test]
    fn other_maps_and_many_sectors_use_the_maps_own_look_up() {
        for map in [
            RegionMap::Sectors(sectors([0.0, 0.0], 0.0, 1)),
            RegionMap::Sectors(sectors([0.0, 0.0], 0.0, 12)),
        ] {
            let lookup = RegionLookup::new(&map);
            assert!(lookup.edges.is_empty());
            for k in 0..100 {
                let (x, y) = (f64::from(k) * 0.37 - 18.0, f64::from(k % 7) - 3.0);
                assert_eq!(lookup.region_at(x, y), map.region_at(x, y));
            }
        }
    }
}
