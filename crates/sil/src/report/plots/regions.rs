//! The terrain map as the figures see it: a region per position, and the regions' names.

/// The terrain map: region index for a position, and the regions' display names.
///
/// The plant's map implements this; [`FnRegionMap`] adapts a closure.
pub trait RegionMap {
    /// Region index of position (x, y) \[m\]; indexes [`RegionMap::region_names`].
    fn region_at(&self, x: f64, y: f64) -> usize;
    /// Display names, one per region index.
    fn region_names(&self) -> Vec<String>;
}

/// A [`RegionMap`] from a closure and a list of names.
pub struct FnRegionMap<F> {
    /// Maps (x, y) \[m\] to a region index.
    pub region: F,
    /// Display names per region index.
    pub names: Vec<String>,
}

impl<F: Fn(f64, f64) -> usize> RegionMap for FnRegionMap<F> {
    fn region_at(&self, x: f64, y: f64) -> usize {
        (self.region)(x, y)
    }
    fn region_names(&self) -> Vec<String> {
        self.names.clone()
    }
}

/// The plant's terrain map, as the figures draw it.
impl RegionMap for ndo_smc_plant::TerrainConfig {
    fn region_at(&self, x: f64, y: f64) -> usize {
        ndo_smc_plant::TerrainConfig::region_at(self, x, y)
    }
    fn region_names(&self) -> Vec<String> {
        ndo_smc_plant::TerrainConfig::region_names(self)
            .into_iter()
            .map(str::to_string)
            .collect()
    }
}
