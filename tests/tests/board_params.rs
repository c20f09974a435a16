//! `ndo-smc-sil board-params`: the file written for the reference scenario and for a
//! drawn robot is accepted by `ndo-smc-ctl load`'s parser and, over the in-process
//! loopback to the firmware's own link service, by the board's validation
//! (`AppConfig::new`); what the board reads back equals the scenario's values (to f32).

// Tests unwrap and panic freely: a panic is a test failure.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

use std::path::PathBuf;
use std::thread;
use std::time::Duration;

use ndo_smc::{ObserverGains, RobotParams, SmcGains};
use ndo_smc_host::pipe::{PipeEnd, pair};
use ndo_smc_host::protocol::RobotWire;
use ndo_smc_host::protocol::{LawWire, ParamGroup, Params};
use ndo_smc_host::sim::SimBoard;
use ndo_smc_host::{Client, ClientOptions, load};
use ndo_smc_sil::export::board::{self, BoardParams};
use ndo_smc_sil::export::shortest::shortest_floats;
use ndo_smc_sil::scenario::Scenario;

fn connect() -> (Client<PipeEnd>, thread::JoinHandle<()>) {
    let (host, mut board_end) = pair();
    let board = thread::spawn(move || {
        let mut board = SimBoard::new();
        board
            .serve(&mut board_end, 1.0, Some(Duration::from_secs(30)))
            .unwrap();
    });
    let (client, _) = Client::connect(host, ClientOptions::default()).unwrap();
    (client, board)
}

fn out_file(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ndo-smc-board-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Writes the file, loads it as `ndo-smc-ctl load` does (every table merged over the
/// board's values, then set) and checks what the board reads back against `expected`.
fn load_and_check(scenario: &Scenario, preset: &str) {
    let path = out_file(&format!("{preset}.toml"));
    let expected = board::write(scenario, preset, "a test", &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let (mut client, board) = connect();
    let groups = load::groups(&doc).unwrap();
    let mut want = vec![ParamGroup::Robot];
    want.extend(expected.motor.map(|_| ParamGroup::Motor));
    want.extend(expected.encoder.map(|_| ParamGroup::Encoder));
    want.extend([ParamGroup::Gains, ParamGroup::Observer]);
    assert_eq!(groups.iter().map(|(g, _)| *g).collect::<Vec<_>>(), want);
    let mut merged = Vec::new();
    for (group, table) in &groups {
        let current = client.get(*group).unwrap();
        merged.push(load::merge(&current, load::section_of(*group), table).unwrap());
    }
    for params in merged {
        client
            .set(params)
            .unwrap_or_else(|e| panic!("{preset}: the board refused {params:?}: {e}"));
    }
    check(&expected, &mut client, preset);
    drop(client);
    board.join().unwrap();
}

fn check(p: &BoardParams, client: &mut Client<PipeEnd>, preset: &str) {
    let Params::Robot(r) = client.get(ParamGroup::Robot).unwrap() else {
        panic!()
    };
    assert_eq!(r, p.robot, "{preset}: robot");
    let Params::Gains(g) = client.get(ParamGroup::Gains).unwrap() else {
        panic!()
    };
    assert_eq!(g, p.gains, "{preset}: gains");
    let Params::Observer(o) = client.get(ParamGroup::Observer).unwrap() else {
        panic!()
    };
    assert_eq!(o, p.observer, "{preset}: observer");
    if let Some(want) = p.encoder {
        let Params::Encoder(e) = client.get(ParamGroup::Encoder).unwrap() else {
            panic!()
        };
        assert_within(
            toml::Table::try_from(want).unwrap(),
            &Params::Encoder(e),
            preset,
        );
    }
    if let Some(want) = p.motor {
        let Params::Motor(m) = client.get(ParamGroup::Motor).unwrap() else {
            panic!()
        };
        assert_within(
            toml::Table::try_from(want).unwrap(),
            &Params::Motor(m),
            preset,
        );
    }
}

/// Every key the file's table sets has that value in the board's group (`group`, as
/// `ndo-smc-ctl get` prints it): the file's tables name only what a scenario knows.
fn assert_within(mut table: toml::Table, group: &Params, preset: &str) {
    shortest_floats(&mut table);
    let got = load::to_table(group).unwrap();
    for (key, value) in &table {
        assert_eq!(got.get(key), Some(value), "{preset}: {key}");
    }
}

/// A 1440-count encoder read through the recommended estimator reaches the board as the
/// scenario's controllers read it, per wheel revolution.
#[test]
fn an_encoder_scenario_s_estimator_reaches_the_board() {
    let s = Scenario::from_toml_str("[plant.sensor.encoder]\ncounts_per_rev = 1440\n").unwrap();
    let p = BoardParams::of(&s, "paper-figures").unwrap();
    assert_eq!(p.encoder.unwrap().counts_per_rev, 1440);
    assert_eq!(
        p.encoder.unwrap().bandwidth,
        s.estimator().unwrap().bandwidth
    );
    load_and_check(&s, "paper-figures");
}

#[test]
fn the_reference_scenario_s_board_file_loads_and_reads_back() {
    let s = Scenario::reference().unwrap();
    let p = BoardParams::of(&s, "paper-figures").unwrap();
    // The values are the scenario's own, not the board's defaults.
    assert_eq!(p.gains, s.smc_ndo.smc);
    assert_eq!(p.observer.gain, s.smc_ndo.observer.gain);
    load_and_check(&s, "paper-figures");
}

/// A small xorshift, so the drawn robot is the same on every run.
fn draw(state: &mut u64, lo: f64, hi: f64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    #[allow(clippy::cast_precision_loss)] // 53 bits are enough for a draw
    let unit = (*state >> 11) as f64 / (1u64 << 53) as f64;
    lo + (hi - lo) * unit
}

#[test]
fn a_drawn_robot_with_its_own_gains_loads_and_reads_back() {
    let mut state = 0x5eed_0fb0_a7d5_u64;
    let mass = draw(&mut state, 5.0, 30.0);
    let track = draw(&mut state, 0.2, 0.5);
    let text = format!(
        "presets = [\"drawn\"]\n\
         [robots.drawn]\n\
         preset = \"paper-figures\"\n\
         mass = {mass}\n\
         yaw_inertia = {}\n\
         wheel_radius = {}\n\
         track_width = {track}\n\
         torque_limit = {}\n\
         [smc_ndo]\n\
         lambda = {}\n\
         switching_gain = {}\n\
         boundary_layer = {}\n\
         law = \"sign\"\n\
         [smc_ndo.observer]\n\
         gain = {}\n\
         discretisation = \"forward-euler\"\n",
        mass * track * track / 6.0,
        draw(&mut state, 0.03, 0.1),
        draw(&mut state, 1.0, 5.0),
        draw(&mut state, 5.0, 40.0),
        draw(&mut state, 2.0, 20.0),
        draw(&mut state, 0.05, 0.5),
        draw(&mut state, 10.0, 100.0),
    );
    let s = Scenario::from_toml_str(&text).unwrap();
    let p = BoardParams::of(&s, "drawn").unwrap();
    assert_eq!(p.gains.law, LawWire::Sign);
    assert!(p.observer.forward_euler);
    #[allow(clippy::cast_possible_truncation)]
    let m = mass as f32;
    assert_eq!(p.robot.mass, m);
    load_and_check(&s, "drawn");
}

/// `table` with every float (nested tables included) set to a value of its own, `first`,
/// `first + 1`, … in key order: a field that a conversion dropped, or took from another
/// field, comes back as its default or its neighbour's value.
fn distinct(mut table: toml::Table, first: f64) -> toml::Table {
    fn set(v: &mut toml::Value, next: &mut f64) {
        match v {
            toml::Value::Float(x) => {
                *x = *next;
                *next += 1.0;
            }
            toml::Value::Table(t) => t.iter_mut().for_each(|(_, v)| set(v, next)),
            _ => {}
        }
    }
    let mut next = first;
    table.iter_mut().for_each(|(_, v)| set(v, &mut next));
    table
}

/// The core's gain types, every field set apart from its default (through their serde
/// form, so a field added to the core is included with no change here), go scenario →
/// `board.toml` → `ndo-smc-ctl load` → the wire → the board's `AppParams` → the wire →
/// `ndo-smc-ctl get` and come back field for field; the robot goes core → wire → core.
#[test]
fn every_core_gain_field_is_carried_from_the_scenario_to_the_board_and_back() {
    let mut smc = distinct(toml::Table::try_from(SmcGains::default()).unwrap(), 1.25);
    smc.insert("law".into(), "sign".into());
    let mut observer = distinct(
        toml::Table::try_from(ObserverGains::default()).unwrap(),
        60.25,
    );
    observer.insert("discretisation".into(), "forward-euler".into());
    let mut section = smc.clone();
    section.insert("observer".into(), toml::Value::Table(observer.clone()));
    let mut doc = toml::Table::new();
    doc.insert("smc_ndo".into(), toml::Value::Table(section));
    let scenario = Scenario::from_toml_str(&toml::to_string(&doc).unwrap()).unwrap();
    assert_eq!(toml::Table::try_from(scenario.smc_ndo.smc).unwrap(), smc);
    assert_eq!(
        toml::Table::try_from(scenario.smc_ndo.observer).unwrap(),
        observer
    );

    let text = BoardParams::of(&scenario, "paper-figures")
        .unwrap()
        .to_toml("a test")
        .unwrap();
    let file: toml::Table = toml::from_str(&text).unwrap();
    let (mut client, board) = connect();
    for (group, table) in load::groups(&file).unwrap() {
        let current = client.get(group).unwrap();
        let merged = load::merge(&current, load::section_of(group), table).unwrap();
        client.set(merged).unwrap();
    }
    let gains = client.get(ParamGroup::Gains).unwrap();
    assert_eq!(
        load::to_table(&gains).unwrap(),
        smc,
        "gains as `get` prints them"
    );
    let Params::Observer(o) = client.get(ParamGroup::Observer).unwrap() else {
        panic!()
    };
    let back = Option::<ObserverGains>::from(o).expect("the observer is on");
    assert_eq!(toml::Table::try_from(back).unwrap(), observer);
    drop(client);
    board.join().unwrap();

    let robot: RobotParams = toml::Value::Table(distinct(
        toml::Table::try_from(RobotParams::default()).unwrap(),
        0.5,
    ))
    .try_into()
    .unwrap();
    assert_eq!(
        toml::Table::try_from(RobotParams::from(RobotWire::from(robot))).unwrap(),
        toml::Table::try_from(robot).unwrap()
    );
}
