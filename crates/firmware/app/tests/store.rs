//! The parameter store: round trip, alternate slots, power cuts, blank and corrupt.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

use ndo_smc_app::link::{Loaded, ParamStore, RECORD_MAX, RamFlash, Settings};

type Flash = RamFlash<RECORD_MAX>;

fn defaults() -> Settings {
    Settings::defaults(0.001)
}

fn changed(gain: f32) -> Settings {
    let mut s = defaults();
    s.params.gains.lambda = gain;
    s.params.robot.mass = 12.5;
    s.params.safety.link_loss = ndo_smc_app::LinkLoss::HoldZero;
    s.telemetry_hz = 200;
    s
}

#[test]
fn a_blank_store_says_so_and_a_saved_record_reads_back() {
    let (mut store, loaded) = ParamStore::open(Flash::new(), &defaults());
    assert_eq!(loaded, Loaded::Blank);
    assert_eq!(store.save(&changed(30.0)).unwrap(), 1);
    let flash = store.flash_mut().clone();
    let (_, loaded) = ParamStore::open(flash, &defaults());
    assert_eq!(
        loaded,
        Loaded::Stored {
            settings: changed(30.0),
            generation: 1
        }
    );
}

#[test]
fn saves_alternate_slots_and_the_newest_wins() {
    let (mut store, _) = ParamStore::open(Flash::new(), &defaults());
    for (k, gain) in [30.0, 31.0, 32.0].into_iter().enumerate() {
        store.save(&changed(gain)).unwrap();
        let written = store.flash_mut().slots.map(|s| s[0] == b'N');
        assert_eq!(written, [true, k > 0], "save {k}");
    }
    let (_, loaded) = ParamStore::open(store.flash_mut().clone(), &defaults());
    assert_eq!(
        loaded,
        Loaded::Stored {
            settings: changed(32.0),
            generation: 3
        }
    );
}

#[test]
fn a_power_cut_at_any_byte_of_a_save_keeps_the_previous_record() {
    let (mut store, _) = ParamStore::open(Flash::new(), &defaults());
    store.save(&changed(30.0)).unwrap();
    let before = store.flash_mut().clone();
    for cut in 0..RECORD_MAX {
        let mut flash = before.clone();
        flash.cut_after = Some(cut);
        let (mut store, _) = ParamStore::open(flash, &defaults());
        let result = store.save(&changed(40.0));
        let mut after = store.flash_mut().clone();
        after.cut_after = None;
        let (_, loaded) = ParamStore::open(after, &defaults());
        match loaded {
            Loaded::Stored {
                settings,
                generation: 1,
            } => {
                assert!(result.is_err(), "cut {cut}: save claimed success");
                assert_eq!(settings, changed(30.0), "cut {cut}");
            }
            Loaded::Stored {
                settings,
                generation: 2,
            } => {
                assert!(result.is_ok(), "cut {cut}");
                assert_eq!(settings, changed(40.0), "cut {cut}");
            }
            other => panic!("cut {cut}: {other:?}"),
        }
    }
}

#[test]
fn a_flipped_bit_anywhere_falls_back_to_the_other_slot_or_reports_corrupt() {
    let (mut store, _) = ParamStore::open(Flash::new(), &defaults());
    store.save(&changed(30.0)).unwrap();
    let one = store.flash_mut().clone();
    store.save(&changed(31.0)).unwrap();
    let two = store.flash_mut().clone();
    // Slot 1 holds generation 2; corrupt it: slot 0 (generation 1) is used.
    for i in 0..120 {
        let mut f = two.clone();
        f.slots[1][i] ^= 0x10;
        let (_, loaded) = ParamStore::open(f, &defaults());
        assert_eq!(
            loaded,
            Loaded::Stored {
                settings: changed(30.0),
                generation: 1
            },
            "byte {i}"
        );
    }
    // Only one record, corrupted: nothing valid, and not blank.
    let mut f = one;
    f.slots[0][20] ^= 0x01;
    let (_, loaded) = ParamStore::open(f, &defaults());
    assert_eq!(loaded, Loaded::Corrupt);
}

#[test]
fn the_control_period_never_comes_from_the_store() {
    let (mut store, _) = ParamStore::open(Flash::new(), &defaults());
    store.save(&changed(30.0)).unwrap();
    let (_, loaded) = ParamStore::open(store.flash_mut().clone(), &Settings::defaults(0.002));
    match loaded {
        Loaded::Stored { settings, .. } => assert_eq!(settings.params.period_s, 0.002),
        other => panic!("{other:?}"),
    }
}
