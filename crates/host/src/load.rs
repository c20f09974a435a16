//! Parameters from a TOML file: one table per group, each key a field of that group.
//!
//! ```toml
//! [robot]
//! mass = 12.0            # kg
//! wheel_radius = 0.05    # m
//! track_width = 0.30     # m
//! [gains]
//! lambda = 20.0
//! law = "boundary-layer"  # or "sign"
//! [safety]
//! command_timeout_s = 0.2
//! link_loss = "hold-zero" # "coast", "brake" or "hold-zero"
//! ```
//!
//! A table may name only some fields: the others keep the board's current values.
//! Unknown tables and keys are errors naming them.

use ndo_smc_protocol::link::{ParamGroup, Params};
use ndo_smc_sil::export::shortest::shortest_floats;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// The group of a TOML table name.
pub fn group_named(name: &str) -> Option<ParamGroup> {
    Some(match name {
        "robot" => ParamGroup::Robot,
        "motor" => ParamGroup::Motor,
        "encoder" => ParamGroup::Encoder,
        "gains" => ParamGroup::Gains,
        "observer" => ParamGroup::Observer,
        "safety" => ParamGroup::Safety,
        "telemetry" => ParamGroup::Telemetry,
        _ => return None,
    })
}

/// The groups a parsed file sets, in `ParamGroup::ALL` order (so cross-checks such as
/// the over-speed limit against the encoder see the new encoder first).
///
/// # Errors
/// A message naming the unknown table.
pub fn groups(file: &toml::Table) -> Result<Vec<(ParamGroup, &toml::Table)>, String> {
    let mut out = Vec::new();
    for (name, value) in file {
        let group = group_named(name).ok_or_else(|| {
            format!(
                "unknown table [{name}] (robot, motor, encoder, gains, observer, safety, telemetry; a SIL scenario names `presets` or [robots.NAME])"
            )
        })?;
        let table = value
            .as_table()
            .ok_or_else(|| format!("[{name}] must be a table"))?;
        out.push((group, table));
    }
    out.sort_by_key(|(g, _)| ParamGroup::ALL.iter().position(|x| x == g));
    Ok(out)
}

/// `current` with the keys of `table` (the file's `[section]`) replaced.
///
/// # Errors
/// A message naming `section.key` for an unknown key or a value of the wrong type.
pub fn merge(current: &Params, section: &str, table: &toml::Table) -> Result<Params, String> {
    Ok(match current {
        Params::Robot(v) => Params::Robot(overlay(v, section, table)?),
        Params::Motor(v) => Params::Motor(overlay(v, section, table)?),
        Params::Encoder(v) => Params::Encoder(overlay(v, section, table)?),
        Params::Gains(v) => Params::Gains(overlay(v, section, table)?),
        Params::Observer(v) => Params::Observer(overlay(v, section, table)?),
        Params::Safety(v) => Params::Safety(overlay(v, section, table)?),
        Params::Telemetry(v) => Params::Telemetry(overlay(v, section, table)?),
    })
}

fn overlay<T: Serialize + DeserializeOwned>(
    current: &T,
    section: &str,
    table: &toml::Table,
) -> Result<T, String> {
    let mut base = toml::Table::try_from(current).map_err(|e| e.to_string())?;
    for (key, value) in table {
        let Some(slot) = base.get_mut(key) else {
            let known: Vec<&str> = base.keys().map(String::as_str).collect();
            return Err(format!(
                "{section}.{key}: unknown field (known: {})",
                known.join(", ")
            ));
        };
        *slot = value.clone();
    }
    toml::Value::Table(base)
        .try_into()
        .map_err(|e: toml::de::Error| format!("{section}: {}", e.message()))
}

/// The section name of a group.
pub fn section_of(group: ParamGroup) -> &'static str {
    match group {
        ParamGroup::Robot => "robot",
        ParamGroup::Motor => "motor",
        ParamGroup::Encoder => "encoder",
        ParamGroup::Gains => "gains",
        ParamGroup::Observer => "observer",
        ParamGroup::Safety => "safety",
        ParamGroup::Telemetry => "telemetry",
    }
}

/// A group as a TOML table, for `get` and for writing a file `load` reads back.
///
/// # Errors
/// Serialisation (not expected for finite values).
pub fn to_table(params: &Params) -> Result<toml::Table, String> {
    let t = match params {
        Params::Robot(v) => toml::Table::try_from(v),
        Params::Motor(v) => toml::Table::try_from(v),
        Params::Encoder(v) => toml::Table::try_from(v),
        Params::Gains(v) => toml::Table::try_from(v),
        Params::Observer(v) => toml::Table::try_from(v),
        Params::Safety(v) => toml::Table::try_from(v),
        Params::Telemetry(v) => toml::Table::try_from(v),
    };
    t.map(|mut t| {
        shortest_floats(&mut t);
        t
    })
    .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_protocol::link::{GainsWire, LawWire};

    const GAINS: Params = Params::Gains(GainsWire {
        lambda: 25.0,
        switching_gain: 12.0,
        boundary_layer: 0.1,
        law: LawWire::BoundaryLayer,
    });

    #[test]
    fn a_partial_table_keeps_the_other_fields() {
        let file: toml::Table = toml::from_str("[gains]\nlambda = 20.0\nlaw = \"sign\"\n").unwrap();
        let groups = groups(&file).unwrap();
        let merged = merge(&GAINS, "gains", groups[0].1).unwrap();
        assert_eq!(
            merged,
            Params::Gains(GainsWire {
                lambda: 20.0,
                switching_gain: 12.0,
                boundary_layer: 0.1,
                law: LawWire::Sign,
            })
        );
    }

    #[test]
    fn unknown_keys_tables_and_wrong_types_are_named() {
        let file: toml::Table = toml::from_str("[gains]\nlamda = 20.0\n").unwrap();
        let e = merge(&GAINS, "gains", groups(&file).unwrap()[0].1).unwrap_err();
        assert!(e.starts_with("gains.lamda: unknown field"), "{e}");
        let file: toml::Table = toml::from_str("[gain]\nlambda = 20.0\n").unwrap();
        assert!(groups(&file).unwrap_err().contains("[gain]"));
        let file: toml::Table = toml::from_str("[gains]\nlambda = \"fast\"\n").unwrap();
        let e = merge(&GAINS, "gains", groups(&file).unwrap()[0].1).unwrap_err();
        assert!(e.starts_with("gains:"), "{e}");
    }
}
