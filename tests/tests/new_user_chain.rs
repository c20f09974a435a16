//! A new user's robot through the whole chain, as the README tells it: a 12 kg robot
//! (r = 0.05 m, track 0.30 m, yaw inertia 0.12 kg m²) on the waypoints (0,0) → (2,0) →
//! (2,1.5) → (0,1.5) at 0.4 m/s, from `new` to a configuration saved on the simulated
//! board. The same library calls the commands make: `new`, `excite` (on a flat floor and
//! on the reference floor's mixed terrain), `identify --scenario … --update`, `tune`,
//! `board-params --gains`, then `ndo-smc-ctl load` and `save` over the in-process link to
//! the firmware's own service.
//!
//! Checked: m and I within 3 % of the plant on the flat floor and within 5 % on the mixed
//! terrain; the tuned gains' held-out cost below the starting gains'; what the board reads
//! back equal to the board file, and `Identify` reporting the stored generation.

// Tests unwrap and panic freely: a panic is a test failure.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

use std::path::{Path, PathBuf};
use std::thread;
use std::time::Duration;

use ndo_smc_host::pipe::pair;
use ndo_smc_host::protocol::{ParamGroup, Params, ParamsSource};
use ndo_smc_host::sim::SimBoard;
use ndo_smc_host::{Client, ClientOptions, load};
use ndo_smc_sil::cli::{NewArgs, Points};
use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::export::board::{self, BoardParams};
use ndo_smc_sil::identify::command::{ExciteRequest, IdentifyRequest, run_excite, run_identify};
use ndo_smc_sil::identify::excite::ExcitationConfig;
use ndo_smc_sil::identify::pipeline::DEFAULT_CUTOFF_HZ;
use ndo_smc_sil::scenario::Scenario;
use ndo_smc_sil::tune::job;

/// The robot's nominal values and the plant's (the starter makes it 10 % heavier).
const MASS: f64 = 12.0;
const YAW: f64 = 0.12;
const PLANT_FACTOR: f64 = 1.1;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("ndo-smc-new-user-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `ndo-smc-sil new --name mybot --mass 12 --yaw-inertia 0.12 --wheel-radius 0.05
/// --track-width 0.30 --waypoints 0,0 2,0 2,1.5 0,1.5 --speed 0.4 --out FILE`.
fn new_scenario(out: &Path) {
    ndo_smc_sil::run::write_starter(&NewArgs {
        out: out.to_path_buf(),
        force: true,
        name: "mybot".into(),
        mass: MASS,
        yaw_inertia: Some(YAW),
        wheel_radius: 0.05,
        track_width: 0.30,
        torque_limit: None,
        path: None,
        waypoints: vec![Points(vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.5], [0.0, 1.5]])],
        speed: Some(0.4),
        encoder_counts: None,
    })
    .unwrap();
}

/// `ndo-smc-sil excite --scenario FILE --log LOG` (the shipped profile).
fn excite(scenario: &Path, log: &Path) {
    run_excite(&ExciteRequest {
        config: ExcitationConfig::default(),
        profile: None,
        write_profile: None,
        scenario: Some(scenario.to_path_buf()),
        preset: None,
        controller: Controller::SmcNdo,
        speed_noise: None,
        log: Some(log.to_path_buf()),
    })
    .unwrap();
}

/// `ndo-smc-sil identify --log LOG --scenario FILE [--update]`: m and I's relative
/// errors against the plant.
fn identify(log: &Path, scenario: &Path, update: bool, out: &Path) -> (f64, f64) {
    let found = run_identify(&IdentifyRequest {
        log: log.to_path_buf(),
        scenario: Some(scenario.to_path_buf()),
        preset: None,
        geometry: None,
        wheel_inertia: None,
        cutoff_hz: DEFAULT_CUTOFF_HZ,
        update,
        name: None,
        out: out.to_path_buf(),
    })
    .unwrap();
    let body = found.estimate.body.unwrap();
    (
        body.mass.value / (MASS * PLANT_FACTOR) - 1.0,
        body.yaw_inertia.value / (YAW * PLANT_FACTOR) - 1.0,
    )
}

#[test]
fn a_new_robot_goes_from_new_to_a_saved_board_configuration() {
    let d = dir();
    let my = d.join("my.toml");
    new_scenario(&my);
    let starter = Scenario::from_file(&my).unwrap();
    assert_eq!(starter.run.duration_s, 18.0, "the path ends at 15.3 s");

    // The flat floor: the reference floor's flat region everywhere.
    let flat = d.join("flat.toml");
    let text = std::fs::read_to_string(&my).unwrap();
    std::fs::write(
        &flat,
        format!("{text}\n[plant.terrain.map.uniform]\nregion = 2\n"),
    )
    .unwrap();
    let flat_log = d.join("flat.csv");
    excite(&flat, &flat_log);
    let (m, i) = identify(&flat_log, &flat, false, &d.join("id-flat"));
    eprintln!("flat floor: m {:+.2} %, I {:+.2} %", 100.0 * m, 100.0 * i);
    assert!(
        m.abs() < 0.03 && i.abs() < 0.03,
        "flat: m {m:+.4}, I {i:+.4}"
    );

    // The mixed terrain of the starter (the reference floor); its robot written into
    // the scenario, as `--update` does.
    let mixed_log = d.join("mixed.csv");
    excite(&my, &mixed_log);
    let (m, i) = identify(&mixed_log, &my, true, &d.join("id-mixed"));
    eprintln!(
        "mixed terrain: m {:+.2} %, I {:+.2} %",
        100.0 * m,
        100.0 * i
    );
    assert!(
        m.abs() < 0.05 && i.abs() < 0.05,
        "mixed: m {m:+.4}, I {i:+.4}"
    );
    let updated = Scenario::from_file(&my).unwrap();
    let robot = updated.robot("mybot").unwrap();
    assert!(
        (robot.mass / (MASS * PLANT_FACTOR) - 1.0).abs() < 0.05,
        "{robot:?}"
    );
    assert_eq!(
        robot.mass_factor, 1.0,
        "the identified robot is the plant now"
    );

    // A small ensemble keeps the test short; the held-out members took no part.
    let text = std::fs::read_to_string(&my).unwrap();
    std::fs::write(
        &my,
        format!("{text}\n[tune]\ntuning_members = 4\nheld_out_members = 4\n"),
    )
    .unwrap();
    let tuned = job::tune(&job::Request {
        scenario: Some(my.clone()),
        controller: Controller::SmcNdo,
        seed: None,
        evaluations: Some(24),
        weights: Vec::new(),
        noise_std_dev: None,
        out: d.join("tune"),
    })
    .unwrap();
    let start = &tuned.record.scenario_gains.held_out;
    let best = &tuned.record.weights[0].tuned.held_out;
    eprintln!(
        "held-out cost: starting gains {:.4}, tuned {:.4}",
        start.cost, best.cost
    );
    assert!(
        best.feasible && best.cost < start.cost,
        "{start:?} vs {best:?}"
    );

    // board-params --gains target/tune/gains.toml
    let gains_file = d.join("tune").join(&tuned.record.weights[0].gains_file);
    let mut scenario = Scenario::from_file(&my).unwrap();
    scenario.smc_ndo = Scenario::from_file(&gains_file).unwrap().smc_ndo;
    let board_file = d.join("board.toml");
    let expected = board::write(&scenario, "mybot", "the test", &board_file).unwrap();
    assert_eq!(expected, BoardParams::of(&scenario, "mybot").unwrap());

    // ndo-smc-ctl load board.toml && ndo-smc-ctl save, on the simulated board.
    let (host, mut board_end) = pair();
    let sim = thread::spawn(move || {
        SimBoard::new()
            .serve(&mut board_end, 1.0, Some(Duration::from_secs(30)))
            .unwrap();
    });
    let (mut client, identity) = Client::connect(host, ClientOptions::default()).unwrap();
    assert_eq!(identity.params, ParamsSource::DefaultsBlank);
    let doc: toml::Table = toml::from_str(&std::fs::read_to_string(&board_file).unwrap()).unwrap();
    for (group, table) in load::groups(&doc).unwrap() {
        let current = client.get(group).unwrap();
        let merged = load::merge(&current, load::section_of(group), table).unwrap();
        client.set(merged).unwrap();
    }
    let generation = client.save().unwrap();
    assert_eq!(
        client.identify().unwrap().params,
        ParamsSource::Stored { generation }
    );
    assert_eq!(
        client.get(ParamGroup::Robot).unwrap(),
        Params::Robot(expected.robot)
    );
    assert_eq!(
        client.get(ParamGroup::Gains).unwrap(),
        Params::Gains(expected.gains)
    );
    assert_eq!(
        client.get(ParamGroup::Observer).unwrap(),
        Params::Observer(expected.observer)
    );
    drop(client);
    sim.join().unwrap();
}
