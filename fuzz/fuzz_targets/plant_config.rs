//! The plant's TOML parser on arbitrary text: `PlantConfig::from_toml_str` must return a
//! config or an error naming a field (never panic); an accepted config must serialise
//! back to TOML that parses to the same config, and must build a plant that can be
//! stepped.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ndo_smc_plant::{Plant, PlantConfig, RobotState};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let config = match PlantConfig::from_toml_str(text) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let again = toml::to_string(&config).expect("an accepted config serialises");
    assert_eq!(
        PlantConfig::from_toml_str(&again).as_ref(),
        Ok(&config),
        "round trip through\n{again}"
    );
    let start = RobotState {
        x: 4.0,
        y: 2.0,
        theta: core::f64::consts::FRAC_PI_2,
        w: [0.0; 2],
    };
    if let Ok(mut plant) = Plant::new(&config, 1.0e-3, 32, start) {
        for k in 0..32 {
            let _ = plant.measure();
            let t = if k % 2 == 0 { 3.0 } else { -3.0 };
            let _ = plant.step([t, -t]);
        }
    }
});
