//! The metrics' sums and extremes in one pass over each range of rows instead of one
//! pass per metric. Each accumulator takes its terms in the order a pass of its own
//! would (row by row, wheel 0 then wheel 1, from the identity of `Sum`), so the bits are
//! those; one pass lets the processor overlap the accumulators' chains of additions.

use crate::sim::trace::{Trace, WHEELS};

/// What `Iterator::sum` starts from for `f64` (so that a sum of no terms is its sum).
fn identity() -> f64 {
    std::iter::empty::<f64>().sum()
}

/// Sums over the window's rows k0..n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Window {
    /// Σ deviation² \[m²\].
    pub dev_sq: f64,
    /// max deviation \[m\] (from 0).
    pub dev_max: f64,
    /// Σ over consecutive rows of Σ_i |τ_i(k) − τ_i(k−1)| \[N m\].
    pub tv: f64,
    /// Σ s_i² \[rad²/s²\].
    pub s_sq: f64,
    /// Σ d_i² \[rad²/s⁴\].
    pub d_sq: f64,
    /// max |d_i| \[rad/s²\] (from 0).
    pub d_peak: f64,
    /// (row, wheel) pairs at the torque limit.
    pub saturated: usize,
    /// Σ (w_i − w_true,i)² \[rad²/s²\].
    pub speed_err_sq: f64,
}

/// [`Window`] of `trace` from row `k0` (at most its length) to its end.
pub(super) fn window(trace: &Trace, k0: usize) -> Window {
    let zero = identity();
    let mut sums = Window {
        dev_sq: zero,
        dev_max: 0.0,
        tv: zero,
        s_sq: zero,
        d_sq: zero,
        d_peak: 0.0,
        saturated: 0,
        speed_err_sq: zero,
    };
    let n = trace.len();
    for k in k0.min(n)..n {
        let dev = trace.deviation[k];
        sums.dev_sq += dev * dev;
        sums.dev_max = f64::max(sums.dev_max, dev);
        if k > k0 {
            let (now, before) = (trace.torque[k], trace.torque[k - 1]);
            let mut step = zero;
            for i in 0..WHEELS {
                step += (now[i] - before[i]).abs();
            }
            sums.tv += step;
        }
        for i in 0..WHEELS {
            let s = trace.s[k][i];
            sums.s_sq += s * s;
            let d = trace.d[k][i];
            sums.d_sq += d * d;
            sums.d_peak = f64::max(sums.d_peak, d.abs());
            sums.saturated += usize::from(trace.saturated[k][i]);
            let e = trace.w[k][i] - trace.w_true[k][i];
            sums.speed_err_sq += e * e;
        }
    }
    sums
}

/// Sums over every row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Whole {
    /// max deviation \[m\] (from 0).
    pub dev_max: f64,
    /// Σ |e_x| \[m\], Σ |e_y| \[m\], Σ |e_θ| \[rad\].
    pub abs_error: [f64; 3],
    /// Σ τ_i² \[N² m²\].
    pub torque_sq: f64,
}

/// [`Whole`] of `trace`.
pub(super) fn whole(trace: &Trace) -> Whole {
    let zero = identity();
    let mut sums = Whole {
        dev_max: 0.0,
        abs_error: [zero; 3],
        torque_sq: zero,
    };
    for k in 0..trace.len() {
        sums.dev_max = f64::max(sums.dev_max, trace.deviation[k]);
        let errors = [trace.e_x[k], trace.e_y[k], trace.e_theta[k]];
        for (sum, e) in sums.abs_error.iter_mut().zip(errors) {
            *sum += e.abs();
        }
        for t in trace.torque[k] {
            sums.torque_sq += t * t;
        }
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::trace::TraceRow;
    use crate::test_util::synthetic;
    use ndo_smc_plant::SplitMix64;

    /// Each sum as a pass of its own, with the iterators the metrics used before.
    fn one_pass_each(tr: &Trace, k0: usize) -> (Window, Whole) {
        let pairs = |v: &[[f64; WHEELS]]| v.iter().flat_map(|p| p.iter()).map(|x| x * x).sum();
        let max = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0, f64::max);
        let abs_sum = |e: &[f64]| e.iter().map(|v| v.abs()).sum::<f64>();
        let speed: Vec<[f64; WHEELS]> = tr.w[k0..]
            .iter()
            .zip(&tr.w_true[k0..])
            .map(|(w, t)| [w[0] - t[0], w[1] - t[1]])
            .collect();
        let window = Window {
            dev_sq: tr.deviation[k0..].iter().map(|d| d * d).sum(),
            dev_max: max(&mut tr.deviation[k0..].iter().copied()),
            tv: tr.torque[k0..]
                .windows(2)
                .map(|p| (0..WHEELS).map(|i| (p[1][i] - p[0][i]).abs()).sum::<f64>())
                .sum(),
            s_sq: pairs(&tr.s[k0..]),
            d_sq: pairs(&tr.d[k0..]),
            d_peak: max(&mut tr.d[k0..].iter().flat_map(|p| p.iter()).map(|v| v.abs())),
            saturated: tr.saturated[k0..].iter().flatten().filter(|&&b| b).count(),
            speed_err_sq: pairs(&speed),
        };
        let whole = Whole {
            dev_max: max(&mut tr.deviation.iter().copied()),
            abs_error: [abs_sum(&tr.e_x), abs_sum(&tr.e_y), abs_sum(&tr.e_theta)],
            torque_sq: pairs(&tr.torque),
        };
        (window, whole)
    }

    #[test]
    fn one_pass_gives_the_bits_of_a_pass_per_sum() {
        let mut rng = SplitMix64::new(11);
        let mut value = |scale: f64| scale * (rng.uniform() - 0.5) * 2.0;
        let rows: Vec<TraceRow> = (0..3000)
            .map(|k| TraceRow {
                x: value(3.0),
                y: value(3.0),
                x_r: value(3.0),
                y_r: value(3.0),
                w: [value(20.0), value(20.0)],
                w_true: [value(20.0), value(20.0)],
                torque: [value(1.0), value(1.0)],
                s: [value(0.1), value(1e-3)],
                d: [value(50.0), value(5.0)],
                e_x: value(1e-3),
                e_y: value(1e-2),
                e_theta: value(1e-1),
                saturated: [k % 7 == 0, k % 11 == 0],
                ..TraceRow::default()
            })
            .collect();
        let tr = synthetic(1e-3, rows.len(), true, |k, _| rows[k]);
        for k0 in [0, 1, 1234, 2999, 3000] {
            let (window_want, whole_want) = one_pass_each(&tr, k0);
            let bits = |w: &Window| {
                [
                    w.dev_sq,
                    w.dev_max,
                    w.tv,
                    w.s_sq,
                    w.d_sq,
                    w.d_peak,
                    w.speed_err_sq,
                ]
                .map(f64::to_bits)
            };
            let got = window(&tr, k0);
            assert_eq!(bits(&got), bits(&window_want), "k0 = {k0}");
            assert_eq!(got.saturated, window_want.saturated, "k0 = {k0}");
            let got = whole(&tr);
            let bits = |w: &Whole| {
                [
                    w.dev_max,
                    w.abs_error[0],
                    w.abs_error[1],
                    w.abs_error[2],
                    w.torque_sq,
                ]
                .map(f64::to_bits)
            };
            assert_eq!(bits(&got), bits(&whole_want));
        }
    }
}
