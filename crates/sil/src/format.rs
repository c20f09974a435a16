//! Numbers as the report and the terminal show them.

/// Formats `v` rounded to three significant digits,
/// switching to exponent form outside [1e-3, 1e5).
pub fn sig(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    // Round to three significant digits first, so that 0.0099999 counts as 0.0100.
    let r: f64 = format!("{v:.2e}").parse().unwrap_or(v);
    let mag = r.abs().log10().floor();
    if (-3.0..5.0).contains(&mag) {
        let decimals = (2.0 - mag).max(0.0) as usize;
        format!("{r:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_keeps_three_significant_digits() {
        assert_eq!(sig(0.012), "0.0120");
        assert_eq!(sig(52.0), "52.0");
        assert_eq!(sig(1234.5), "1230");
        assert_eq!(sig(-0.5), "-0.500");
        assert_eq!(sig(2.5e-7), "2.50e-7");
        assert_eq!(sig(0.0), "0");
        assert_eq!(sig(0.009_999_999), "0.0100");
        assert_eq!(sig(9.9996), "10.0");
        assert_eq!(sig(f64::NAN), "NaN");
    }
}
