//! Configuration loading: defaults, presets, round trip, and one test per rejected value.

use ndo_smc_plant::{
    ConfigError, Plant, PlantConfig, Preset, RobotConfig, RobotState, TerrainConfig,
};

fn error(toml: &str) -> ConfigError {
    match PlantConfig::from_toml_str(toml) {
        Ok(config) => panic!("accepted: {config:?}"),
        Err(e) => e,
    }
}

/// Asserts the error's path and line, and that its message contains `says`.
fn rejects(toml: &str, path: &str, line: usize, says: &str) {
    let e = error(toml);
    assert_eq!(e.path, path, "{e}");
    assert_eq!(e.line, Some(line), "{e}");
    assert!(e.message.contains(says), "{e}");
}

#[test]
fn a_stray_control_character_is_named_with_its_line() {
    // `toml` itself gives an empty message here (found by fuzzing the SIL's parser).
    rejects("[robot]\n# mass\u{b}\nmass = 15.0\n", "", 2, "U+000B");
}

#[test]
fn empty_document_is_the_reference_plant() {
    let config = PlantConfig::from_toml_str("").unwrap();
    assert_eq!(config, PlantConfig::default());
    assert_eq!(config.seed, 20250930);
    assert_eq!(config.robot, RobotConfig::preset(Preset::PaperFigures));
    assert_eq!(config.robot.wheel_radius, 0.05);
    assert_eq!(config.robot.mass_factor, 1.1);
    assert_eq!(config.robot.inertia_factor, 1.1);
    assert!(config.motor.is_none());
    assert!(config.sensor.encoder.is_none() && config.sensor.speed_noise.is_none());
    config.validate().unwrap();
}

#[test]
fn preset_and_overrides() {
    let config = PlantConfig::from_toml_str(
        "[robot]\npreset = \"paper-table\"\nmass = 16.0\nmass_factor = 1.0\n",
    )
    .unwrap();
    assert_eq!(config.robot.wheel_radius, 0.03);
    assert_eq!(config.robot.mass, 16.0);
    assert_eq!(config.robot.mass_factor, 1.0);
    assert_eq!(config.robot.inertia_factor, 1.1);
    assert_eq!(config.robot.yaw_inertia, 0.27);
}

#[test]
fn every_section_round_trips_through_toml() {
    let toml = format!(
        r#"
        seed = 7
        [robot]
        com_offset = 0.01
        [sensor.encoder]
        counts_per_rev = 4096
        [sensor.speed_noise]
        std_dev = 0.005
        seed = 3
        [motor]
        gear_ratio = 30.0
        {TWO_REGIONS}
        [terrain.map.grid]
        origin = [0.0, 0.0]
        cell_size = [1.0, 1.0]
        cells = [[0, 1], [1, 0]]
        outside = 1
    "#
    );
    let config = PlantConfig::from_toml_str(&toml).unwrap();
    assert_eq!(config.seed, 7);
    assert_eq!(config.motor.as_ref().unwrap().gear_ratio, 30.0);
    assert_eq!(config.motor.as_ref().unwrap().resistance, 1.0);
    let again = PlantConfig::from_toml_str(&config.to_toml_string()).unwrap();
    assert_eq!(again, config);
    let default = PlantConfig::default();
    assert_eq!(
        PlantConfig::from_toml_str(&default.to_toml_string()).unwrap(),
        default
    );
}

#[test]
fn display_names_path_and_line() {
    let e = error("seed = 1\n\n[robot]\nmass = -15.0\n");
    assert_eq!(e.to_string(), "robot.mass (line 4): must be > 0");
    let e = ConfigError::new("robot.mass", "must be > 0");
    assert_eq!(e.to_string(), "robot.mass: must be > 0");
}

#[test]
fn negative_mass() {
    rejects("[robot]\nmass = -1.0\n", "robot.mass", 2, "must be > 0");
}

#[test]
fn zero_wheel_radius() {
    rejects(
        "[robot]\n\nwheel_radius = 0.0\n",
        "robot.wheel_radius",
        3,
        "must be > 0",
    );
}

#[test]
fn non_finite_numbers() {
    rejects(
        "[robot]\nyaw_inertia = nan\n",
        "robot.yaw_inertia",
        2,
        "finite",
    );
    rejects(
        "[robot]\ncom_offset = inf\n",
        "robot.com_offset",
        2,
        "finite",
    );
    rejects(
        "[motor]\nresistance = -inf\n",
        "motor.resistance",
        2,
        "finite",
    );
}

#[test]
fn negative_friction_and_factors() {
    rejects(
        "[robot]\nviscous_friction = -0.1\n",
        "robot.viscous_friction",
        2,
        ">= 0",
    );
    rejects(
        "[robot]\nmass_factor = 0.0\n",
        "robot.mass_factor",
        2,
        "> 0",
    );
    rejects(
        "[robot]\ntorque_limit = 0.0\n",
        "robot.torque_limit",
        2,
        "> 0",
    );
}

#[test]
fn unknown_fields() {
    rejects(
        "[robot]\nmass = 15.0\nmasss = 1.0\n",
        "robot.masss",
        3,
        "unknown field `masss`",
    );
    rejects("colour = \"red\"\n", "colour", 1, "unknown field `colour`");
    rejects(
        "[terrain.map.sectors]\ncentre = [0.0, 0.0]\n",
        "terrain.map.sectors.centre",
        2,
        "unknown field `centre`",
    );
    rejects(
        "[sensor.encoder]\ncounts_per_rev = 1\nlines = 2\n",
        "sensor.encoder.lines",
        3,
        "lines",
    );
}

#[test]
fn unknown_map_layout_and_preset() {
    rejects(
        "[terrain.map.hexagons]\nsize = 1.0\n",
        "terrain.map",
        1,
        "hexagons",
    );
    rejects("[robot]\npreset = \"paper\"\n", "robot.preset", 2, "paper");
}

#[test]
fn wrong_type() {
    rejects("[robot]\nmass = \"heavy\"\n", "robot.mass", 2, "");
    rejects("seed = -1\n", "seed", 1, "");
}

const TWO_REGIONS: &str = r#"
[[terrain.regions]]
name = "a"
mu_rr = 0.1
c_v = 0.0
sigma_f = 1.0
[[terrain.regions]]
name = "b"
mu_rr = 0.0
c_v = 0.0
sigma_f = 0.0
"#;

#[test]
fn overlapping_polygons() {
    let toml = format!(
        "{TWO_REGIONS}[terrain.map.polygons]\noutside = 0\n\
         [[terrain.map.polygons.polygons]]\nregion = 1\nvertices = [[0,0],[2,0],[2,2],[0,2]]\n\
         [[terrain.map.polygons.polygons]]\nregion = 0\nvertices = [[1,1],[3,1],[3,3],[1,3]]\n"
    );
    let e = error(&toml);
    assert_eq!(e.path, "terrain.map.polygons.polygons[1]", "{e}");
    assert!(e.message.contains("overlaps polygon 0"), "{e}");
    assert_eq!(e.line, Some(17), "{e}");
}

#[test]
fn overlap_cases_without_edge_crossings() {
    let case = |a: &str, b: &str| {
        format!(
            "{TWO_REGIONS}[terrain.map.polygons]\noutside = 0\n\
             [[terrain.map.polygons.polygons]]\nregion = 1\nvertices = {a}\n\
             [[terrain.map.polygons.polygons]]\nregion = 1\nvertices = {b}\n"
        )
    };
    let square = "[[0,0],[2,0],[2,2],[0,2]]";
    let nested = "[[0.5,0.5],[1,0.5],[1,1]]";
    let same_reversed = "[[0,2],[2,2],[2,0],[0,0]]";
    let neighbour = "[[2,0],[4,0],[4,2],[2,2]]";
    let corner_touch = "[[2,2],[3,2],[3,3]]";
    assert!(error(&case(square, nested)).message.contains("overlaps"));
    assert!(error(&case(nested, square)).message.contains("overlaps"));
    assert!(
        error(&case(square, same_reversed))
            .message
            .contains("overlaps")
    );
    PlantConfig::from_toml_str(&case(square, neighbour)).unwrap();
    PlantConfig::from_toml_str(&case(square, corner_touch)).unwrap();
}

#[test]
fn empty_and_degenerate_polygons() {
    let polygon = |vertices: &str| {
        format!(
            "{TWO_REGIONS}[terrain.map.polygons]\noutside = 0\n\
             [[terrain.map.polygons.polygons]]\nregion = 1\nvertices = {vertices}\n"
        )
    };
    let path = "terrain.map.polygons.polygons[0].vertices";
    rejects(&polygon("[]"), path, 16, "at least 3");
    rejects(&polygon("[[0,0],[1,1]]"), path, 16, "at least 3");
    rejects(&polygon("[[0,0],[1,1],[2,2]]"), path, 16, "no area");
    rejects(&polygon("[[0,0],[4,0],[0,2],[1,3]]"), path, 16, "simple");
    rejects(
        &polygon("[[0,0],[1,0],[nan,1]]"),
        &format!("{path}[2]"),
        16,
        "finite",
    );
}

#[test]
fn empty_region_list() {
    rejects(
        "[terrain]\nregions = []\n",
        "terrain.regions",
        2,
        "at least one region",
    );
}

#[test]
fn region_values_and_names() {
    let bad = TWO_REGIONS.replace("mu_rr = 0.0", "mu_rr = -0.01");
    rejects(&bad, "terrain.regions[1].mu_rr", 9, ">= 0");
    let dup = TWO_REGIONS.replace("name = \"b\"", "name = \"a\"");
    rejects(&dup, "terrain.regions[1].name", 8, "duplicate");
    let blank = TWO_REGIONS.replace("name = \"b\"", "name = \" \"");
    rejects(&blank, "terrain.regions[1].name", 8, "empty");
}

#[test]
fn region_index_out_of_range() {
    let toml = format!("{TWO_REGIONS}[terrain.map.sectors]\nregions = [0, 1, 2]\n");
    rejects(&toml, "terrain.map.sectors.regions[2]", 13, "out of range");
    let toml = format!("{TWO_REGIONS}[terrain.map.uniform]\nregion = 5\n");
    rejects(&toml, "terrain.map.uniform.region", 13, "out of range");
    // The default map has three sectors: two regions alone leave sector 2 without one.
    rejects(
        TWO_REGIONS,
        "terrain.map.sectors.regions[2]",
        2,
        "out of range",
    );
}

#[test]
fn empty_sector_list_and_bad_start_angle() {
    rejects(
        "[terrain.map.sectors]\nregions = []\n",
        "terrain.map.sectors.regions",
        2,
        "at least one",
    );
    rejects(
        "[terrain.map.sectors]\nstart_angle_deg = 360.0\n",
        "terrain.map.sectors.start_angle_deg",
        2,
        "[0, 360)",
    );
}

#[test]
fn grid_errors() {
    let grid = |body: &str| format!("{TWO_REGIONS}[terrain.map.grid]\norigin = [0.0, 0.0]\n{body}");
    rejects(
        &grid("cell_size = [1.0, 0.0]\ncells = [[0]]\noutside = 0\n"),
        "terrain.map.grid.cell_size[1]",
        14,
        "> 0",
    );
    rejects(
        &grid("cell_size = [1.0, 1.0]\ncells = []\noutside = 0\n"),
        "terrain.map.grid.cells",
        15,
        "empty grid",
    );
    rejects(
        &grid("cell_size = [1.0, 1.0]\ncells = [[0, 1], [1]]\noutside = 0\n"),
        "terrain.map.grid.cells[1]",
        15,
        "row 0 has 2",
    );
    rejects(
        &grid("cell_size = [1.0, 1.0]\ncells = [[0, 1]]\noutside = 2\n"),
        "terrain.map.grid.outside",
        16,
        "out of range",
    );
}

#[test]
fn sensor_and_motor_errors() {
    rejects(
        "[sensor.encoder]\ncounts_per_rev = 0\n",
        "sensor.encoder.counts_per_rev",
        2,
        "> 0",
    );
    rejects(
        "[sensor.speed_noise]\nstd_dev = -1.0\nseed = 1\n",
        "sensor.speed_noise.std_dev",
        2,
        ">= 0",
    );
    rejects(
        "[motor]\ngear_efficiency = 1.5\n",
        "motor.gear_efficiency",
        2,
        "<= 1",
    );
    rejects(
        "[motor]\nsupply_voltage = 0.0\n",
        "motor.supply_voltage",
        2,
        "> 0",
    );
}

#[test]
fn validate_without_a_file_has_no_line() {
    let config = PlantConfig {
        terrain: TerrainConfig {
            regions: Vec::new(),
            ..TerrainConfig::default()
        },
        ..PlantConfig::default()
    };
    let e = config.validate().unwrap_err();
    assert_eq!((e.path.as_str(), e.line), ("terrain.regions", None));
}

#[test]
fn plant_rejects_bad_period_and_initial_state() {
    let config = PlantConfig::default();
    let ok = RobotState::default();
    let e = Plant::new(&config, 0.0, 10, ok).unwrap_err();
    assert_eq!(e.path, "period_s");
    let e = Plant::new(&config, f64::NAN, 10, ok).unwrap_err();
    assert_eq!(e.path, "period_s");
    let bad = RobotState {
        theta: f64::INFINITY,
        ..ok
    };
    assert_eq!(
        Plant::new(&config, 1e-3, 10, bad).unwrap_err().path,
        "initial.theta"
    );
    let mut invalid = config.clone();
    invalid.robot.track_width = -0.05;
    let e = Plant::new(&invalid, 1e-3, 10, ok).unwrap_err();
    assert_eq!(e.path, "robot.track_width");
}

#[test]
fn shared_noise_table_must_match_the_period() {
    let config = PlantConfig::default();
    let table = ndo_smc_plant::NoiseTable::new(config.seed, 2e-3, 10);
    let e = Plant::with_noise(&config, 1e-3, table, RobotState::default()).unwrap_err();
    assert_eq!(e.path, "noise");
}
