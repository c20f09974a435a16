//! Region lookup: the spec's sectors at their borders and across the angle wrap, and custom maps.

use ndo_smc_plant::{
    GridMap, Plant, PlantConfig, Polygon, PolygonMap, RegionMap, RobotState, SectorMap,
    TerrainConfig,
};

/// Point at polar angle `deg` and radius `radius` around (2, 2).
fn at(deg: f64, radius: f64) -> (f64, f64) {
    let a = deg.to_radians();
    (2.0 + radius * a.cos(), 2.0 + radius * a.sin())
}

#[test]
fn default_terrain_is_the_spec_three_sectors() {
    let terrain = TerrainConfig::default();
    assert_eq!(
        terrain.region_names(),
        ["very rough", "slightly rough", "flat"]
    );
    let r = &terrain.regions;
    assert_eq!((r[0].mu_rr, r[0].c_v, r[0].sigma_f), (0.08, 1.0, 12.0));
    assert_eq!((r[1].mu_rr, r[1].c_v, r[1].sigma_f), (0.04, 0.5, 4.0));
    assert_eq!((r[2].mu_rr, r[2].c_v, r[2].sigma_f), (0.015, 0.2, 0.5));
    let RegionMap::Sectors(sectors) = &terrain.map else {
        panic!("default map is not the sector map");
    };
    assert_eq!(sectors.center, [2.0, 2.0]);
    let edges = sectors.edges();
    assert_eq!(edges.len(), 3);
    assert!((edges[1] - 120_f64.to_radians()).abs() < 1e-15);
    assert!((edges[2] - 240_f64.to_radians()).abs() < 1e-15);
}

#[test]
fn sector_interiors_and_borders() {
    let terrain = TerrainConfig::default();
    let region = |deg: f64| {
        let (x, y) = at(deg, 1.5);
        terrain.region_at(x, y)
    };
    for (deg, expected) in [
        (0.0, 0),
        (60.0, 0),
        (119.999, 0),
        (120.001, 1),
        (180.0, 1),
        (239.999, 1),
        (240.001, 2),
        (300.0, 2),
        (359.999, 2),
        (360.001, 0),
    ] {
        assert_eq!(region(deg), expected, "{deg}°");
    }
    // Exactly on the axes: +x is 0° (very rough), −x is 180°, −y is 270°.
    assert_eq!(terrain.region_at(3.0, 2.0), 0);
    assert_eq!(terrain.region_at(1.0, 2.0), 1);
    assert_eq!(terrain.region_at(2.0, 1.0), 2);
    assert_eq!(terrain.region_at(2.0, 3.0), 0);
    // The centre itself: atan2(0, 0) = 0.
    assert_eq!(terrain.region_at(2.0, 2.0), 0);
}

#[test]
fn angle_wrap_just_below_the_positive_x_axis_is_flat() {
    let terrain = TerrainConfig::default();
    // atan2(−ε, 1) = −ε, reduced to 2π − ε, which rounds to exactly 2π for tiny ε:
    // the spec's min(floor(·), 2) keeps it in the last sector.
    let below = 2.0_f64.next_down(); // y − 2 = −2.2e-16
    assert_eq!(terrain.region_at(3.0, below), 2);
    assert_eq!(terrain.region_at(3.0, 2.0 - 1e-9), 2);
    let origin = SectorMap {
        center: [0.0, 0.0],
        ..SectorMap::default()
    };
    assert_eq!(origin.sector_at(1.0, -1e-300), 2);
    assert_eq!(
        origin.sector_at(1.0, -0.0),
        0,
        "atan2(−0, 1) = −0 is not below 0"
    );
    // On −x, atan2 is +π for y = +0 and −π for y = −0: both reduce to 180°.
    assert_eq!(origin.sector_at(-1.0, 0.0), 1);
    assert_eq!(origin.sector_at(-1.0, -0.0), 1);
    assert_eq!(terrain.region_at(1.0, below), 1);
}

#[test]
fn rotated_sector_map() {
    let map = SectorMap {
        center: [0.0, 0.0],
        start_angle_deg: 90.0,
        regions: vec![1, 0],
    };
    assert_eq!(map.region_at(0.0, 1.0), 1); // 90°: start of sector 0
    assert_eq!(map.region_at(-1.0, 0.1), 1); // ~174°
    assert_eq!(map.region_at(0.0, -1.0), 0); // 270°: sector 1
    assert_eq!(map.region_at(1.0, 0.0), 0); // 0° = 360°: still sector 1
    assert_eq!(map.region_at(1.0, 1.0), 0); // 45°: wrapped, sector 1
}

fn square(region: usize, x0: f64, y0: f64, side: f64) -> Polygon {
    Polygon {
        region,
        vertices: vec![
            [x0, y0],
            [x0 + side, y0],
            [x0 + side, y0 + side],
            [x0, y0 + side],
        ],
    }
}

#[test]
fn polygon_map_lookup_with_shared_edge_and_concave_shape() {
    let l_shape = Polygon {
        region: 2,
        vertices: vec![
            [2.0, 0.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [3.0, 2.0],
            [3.0, 1.0],
            [2.0, 1.0],
        ],
    };
    let map = PolygonMap {
        outside: 0,
        polygons: vec![square(1, 0.0, 0.0, 2.0), l_shape],
    };
    assert_eq!(map.region_at(1.0, 1.0), 1);
    assert_eq!(map.region_at(2.5, 0.5), 2);
    assert_eq!(map.region_at(2.5, 1.5), 0, "in the L's notch");
    assert_eq!(map.region_at(3.5, 1.5), 2);
    assert_eq!(map.region_at(-0.1, 1.0), 0);
    // A point on the shared edge x = 2 belongs to exactly one polygon.
    let on_edge = [0.5, 0.75].map(|y| {
        map.polygons
            .iter()
            .filter(|p| {
                let alone = PolygonMap {
                    outside: 0,
                    polygons: vec![(*p).clone()],
                };
                alone.region_at(2.0, y) != 0
            })
            .count()
    });
    assert_eq!(on_edge, [1, 1]);
}

#[test]
fn unvalidated_degenerate_maps_do_not_panic() {
    let polygons = PolygonMap {
        outside: 4,
        polygons: vec![Polygon {
            region: 1,
            vertices: vec![],
        }],
    };
    assert_eq!(polygons.region_at(0.0, 0.0), 4);
    let grid = GridMap {
        origin: [0.0, 0.0],
        cell_size: [0.0, 1.0],
        cells: vec![],
        outside: 2,
    };
    assert_eq!(grid.region_at(1.0, 0.5), 2);
    let sectors = SectorMap {
        regions: vec![],
        ..SectorMap::default()
    };
    assert_eq!(sectors.region_at(5.0, 5.0), 0);
}

#[test]
fn grid_map_lookup_including_off_grid_and_nan() {
    let grid = GridMap {
        origin: [-1.0, 0.0],
        cell_size: [0.5, 1.0],
        cells: vec![vec![0, 1, 2], vec![2, 2, 1]],
        outside: 3,
    };
    assert_eq!(grid.region_at(-1.0, 0.0), 0);
    assert_eq!(grid.region_at(-0.49, 0.5), 1);
    assert_eq!(grid.region_at(0.25, 0.99), 2);
    assert_eq!(grid.region_at(0.25, 1.0), 1);
    assert_eq!(grid.region_at(-0.75, 1.5), 2);
    assert_eq!(grid.region_at(0.5, 0.5), 3, "right of the grid");
    assert_eq!(grid.region_at(-1.01, 0.5), 3, "left of the grid");
    assert_eq!(grid.region_at(0.0, 2.0), 3, "above the grid");
    assert_eq!(grid.region_at(0.0, -0.01), 3, "below the grid");
    assert_eq!(grid.region_at(f64::NAN, 0.5), 3);
}

#[test]
fn custom_floor_from_toml_drives_the_plant_through_its_regions() {
    let toml = r#"
        [[terrain.regions]]
        name = "tiles"
        mu_rr = 0.01
        c_v = 0.1
        sigma_f = 0.0
        [[terrain.regions]]
        name = "rug"
        mu_rr = 0.05
        c_v = 0.8
        sigma_f = 2.0

        [terrain.map.polygons]
        outside = 0
        [[terrain.map.polygons.polygons]]
        region = 1
        vertices = [[0.2, -1.0], [0.4, -1.0], [0.4, 1.0], [0.2, 1.0]]
    "#;
    let config = PlantConfig::from_toml_str(toml).unwrap();
    assert_eq!(config.terrain.region_names(), ["tiles", "rug"]);
    let initial = RobotState {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
        w: [0.0, 0.0],
    };
    let mut plant = Plant::new(&config, 1e-3, 3000, initial).unwrap();
    let mut visited = Vec::new();
    for _ in 0..3000 {
        let info = plant.step([0.5, 0.5]);
        if visited.last() != Some(&info.region) {
            visited.push(info.region);
        }
    }
    assert!(plant.state().x > 0.5, "{:?}", plant.state());
    assert_eq!(visited, [0, 1, 0]);
}
