//! `f32` values in TOML as the `f32` they are: TOML floats are `f64`, so an `f32`
//! serialised into a table prints as 0.05000000074505806; this prints 0.05, which parses
//! back to the same `f32`. Shared by `board-params` and the host's `ndo-smc-ctl get` /
//! `load` (the host depends on this crate, never the other way).

/// Every float of `table`, of its arrays and of its nested tables, as the shortest
/// decimal of the `f32` it was (all the parameter files' floats came from `f32`).
pub fn shortest_floats(table: &mut toml::Table) {
    table.iter_mut().for_each(|(_, v)| shorten(v));
}

fn shorten(v: &mut toml::Value) {
    match v {
        toml::Value::Float(x) => {
            #[allow(clippy::cast_possible_truncation)] // the value came from an f32
            let narrow = *x as f32;
            if let Ok(short) = narrow.to_string().parse::<f64>() {
                *x = short;
            }
        }
        toml::Value::Array(a) => a.iter_mut().for_each(shorten),
        toml::Value::Table(t) => shortest_floats(t),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_f32s_print_short_and_read_back_exactly() {
        let mut t = toml::Table::new();
        let mut inner = toml::Table::new();
        inner.insert("x".into(), toml::Value::Float(f64::from(0.05_f32)));
        inner.insert(
            "pair".into(),
            toml::Value::Array(vec![toml::Value::Float(f64::from(0.1_f32))]),
        );
        t.insert("group".into(), toml::Value::Table(inner));
        shortest_floats(&mut t);
        let text = toml::to_string(&t).unwrap();
        assert!(
            text.contains("x = 0.05\n") && text.contains("pair = [0.1]"),
            "{text}"
        );
        let back: toml::Table = toml::from_str(&text).unwrap();
        #[allow(clippy::cast_possible_truncation)]
        let x = back["group"]["x"].as_float().unwrap() as f32;
        assert_eq!(x, 0.05_f32);
    }
}
