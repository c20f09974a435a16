//! A timed command profile (`play FILE.csv`).
//!
//! CSV with a header: `t_s` and either `w_r_rad_s`, `w_l_rad_s` (wheel speeds) or
//! `v_m_s`, `omega_rad_s` (body twist, turned into wheel speeds with the board's
//! geometry). Each row holds from its time until the next row's.

use crate::kinematics::Geometry;

/// One step of a profile: from `t_s` \[s\], wheel speeds `[right, left]` [rad/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Start time \[s\].
    pub t_s: f64,
    /// Wheel speeds [rad/s].
    pub w: [f64; 2],
}

/// Parses a profile.
///
/// # Errors
/// A message naming the line and column for a missing column, a number that does not
/// parse or is not finite, or a time that does not increase.
pub fn parse(text: &str, geometry: &Geometry) -> Result<Vec<Step>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| header.iter().position(|h| h == name);
    let t = col("t_s").ok_or("missing column t_s")?;
    let wheels = col("w_r_rad_s").zip(col("w_l_rad_s"));
    let twist = col("v_m_s").zip(col("omega_rad_s"));
    if wheels.is_none() && twist.is_none() {
        return Err("needs columns w_r_rad_s, w_l_rad_s or v_m_s, omega_rad_s".to_owned());
    }
    let mut steps: Vec<Step> = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| format!("line {line}: {e}"))?;
        let num = |c: usize| -> Result<f64, String> {
            let text = record.get(c).unwrap_or("");
            let x: f64 = text
                .parse()
                .map_err(|_| format!("line {line}, {}: not a number: {text:?}", &header[c]))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(format!("line {line}, {}: not finite", &header[c]))
            }
        };
        let t_s = num(t)?;
        if let Some(prev) = steps.last()
            && t_s <= prev.t_s
        {
            return Err(format!("line {line}, t_s: {t_s} does not increase"));
        }
        let w = match (wheels, twist) {
            (Some((r, l)), _) => [num(r)?, num(l)?],
            (None, Some((v, o))) => geometry.wheels(num(v)?, num(o)?),
            (None, None) => unreachable!("checked above"),
        };
        steps.push(Step { t_s, w });
    }
    if steps.is_empty() {
        return Err("no rows".to_owned());
    }
    Ok(steps)
}

/// The wheel speeds at time `t_s` \[s\] (the last step started by then; zero before).
pub fn at(steps: &[Step], t_s: f64) -> [f64; 2] {
    steps
        .iter()
        .take_while(|s| s.t_s <= t_s)
        .last()
        .map_or([0.0, 0.0], |s| s.w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::TEST_GEOMETRY as G;

    #[test]
    fn twist_rows_become_wheel_speeds_and_hold_until_the_next() {
        let steps = parse("t_s,v_m_s,omega_rad_s\n0,0.5,0\n1.5,0,1\n", &G).unwrap();
        assert_eq!(at(&steps, 0.7), [10.0, 10.0]);
        let [r, l] = at(&steps, 2.0);
        assert!((r - 4.0).abs() < 1e-12 && (l + 4.0).abs() < 1e-12);
    }

    #[test]
    fn bad_rows_are_named_by_line() {
        let e = parse("t_s,w_r_rad_s,w_l_rad_s\n0,1,1\n0,2,2\n", &G).unwrap_err();
        assert!(e.starts_with("line 3, t_s"), "{e}");
        let e = parse("t_s,w_r_rad_s,w_l_rad_s\n0,x,1\n", &G).unwrap_err();
        assert!(e.starts_with("line 2, w_r_rad_s"), "{e}");
        assert!(
            parse("t_s,speed\n0,1\n", &G)
                .unwrap_err()
                .contains("needs columns")
        );
    }
}
