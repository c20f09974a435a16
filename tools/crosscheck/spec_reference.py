#!/usr/bin/env python3
"""An independent implementation of the reference scenario, for cross-checking the Rust harness.

Written from the text of the reference scenario alone (docs/spec.md: errata §1, robot §2, plant,
terrain and noise §3, control §4, metrics §5), in a different language and in f64 throughout, sharing
no code with the Rust crates. It re-runs the reference scenario and compares its metrics with a
`metrics.json` written by `cargo xtask sil`: if the two disagree beyond the stated tolerances, one of
them does not implement the scenario.

    python3 tools/crosscheck/spec_reference.py target/sil/metrics.json

Standard library only (CI needs nothing installed). About one second per run.
"""

import json
import math
import sys

# --- terrain noise: SplitMix64 -> Box-Muller -> two first-order sections --------------------------

MASK64 = (1 << 64) - 1
SEED = 20250930


class SplitMix64:
    def __init__(self, seed):
        self.state = seed & MASK64

    def next_u64(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        return z ^ (z >> 31)

    def uniform(self):
        """Uniform in (0, 1]."""
        return ((self.next_u64() >> 11) + 1) * 2.0**-53


def terrain_noise(periods, period_s, seed=SEED):
    rng = SplitMix64(seed)
    a = math.exp(-8.0 * period_s)
    gain = ((1 - a) ** 4 * (1 + a * a) / (1 - a * a) ** 3) ** -0.5
    x1, x2, out = [0.0, 0.0], [0.0, 0.0], []
    for _ in range(periods):
        u1 = rng.uniform()
        u2 = rng.uniform()
        rho = math.sqrt(-2.0 * math.log(u1))
        g = (rho * math.cos(2 * math.pi * u2), rho * math.sin(2 * math.pi * u2))
        for i in range(2):
            x1[i] = a * x1[i] + (1 - a) * gain * g[i]
            x2[i] = a * x2[i] + (1 - a) * x1[i]
        out.append((x2[0], x2[1]))
    return out


# --- model ---------------------------------------------------------------------------------------

WHEEL_RADIUS = {"paper-figures": 0.05, "paper-table": 0.03}
# (mu_rr, c_v [N s/m], sigma_f [N]) of the sectors very rough, slightly rough, flat.
REGIONS = [(0.08, 1.0, 12.0), (0.04, 0.5, 4.0), (0.015, 0.2, 0.5)]
TORQUE_LIMIT = 3.0


def inv2(a):
    det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    return [[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]]


def mat_vec(a, v):
    return [a[0][0] * v[0] + a[0][1] * v[1], a[1][0] * v[0] + a[1][1] * v[1]]


def clamp(x, lo, hi):
    return max(lo, min(hi, x))


def run(preset, controller, duration_s=40.0, period_s=1e-3):
    """One closed-loop run; returns the per-period rows needed for the metrics."""
    m, inertia, r, b, i_w, b_w = 15.0, 0.27, WHEEL_RADIUS[preset], 0.05, 0.0075, 0.005
    wheel_map = [[r / 2, r / 2], [r / b, -r / b]]
    wheel_map_inv = inv2(wheel_map)

    def wheel_inertia(mass, yaw):
        return [
            [
                wheel_map[0][i] * mass * wheel_map[0][j]
                + wheel_map[1][i] * yaw * wheel_map[1][j]
                + (i_w if i == j else 0.0)
                for j in range(2)
            ]
            for i in range(2)
        ]

    m_n = wheel_inertia(m, inertia)
    m_n_inv = inv2(m_n)
    m_p_inv = inv2(wheel_inertia(1.1 * m, 1.1 * inertia))
    normal_load = 1.1 * m * 9.81 / 2
    periods = int(round(duration_s / period_s))
    noise = terrain_noise(periods, period_s)

    lam, k_sw, phi, gain_l = 25.0, 12.0, 0.1, 50.0
    beta = math.exp(-gain_l * period_s)
    c = (1 - beta) / period_s
    k_x, k_y, k_th = 3.0, 25.0, 10.0
    j = m_n[0][0] - m_n[0][1] if controller == "pid" else m_n[0][0] + m_n[0][1]
    k_p = 25.0 * j
    k_i = k_p * 25.0 / 4.0

    state = [4.0, 2.0, math.pi / 2, 0.0, 0.0]
    z = [-c * state[3], -c * state[4]]
    integral = [0.0, 0.0]
    rows = []
    for k in range(periods):
        t = k * period_s
        x_r, y_r = 2 + 2 * math.cos(0.4 * t), 2 + 2 * math.sin(0.4 * t)
        th_r, v_r, om_r = 0.4 * t + math.pi / 2, 0.8, 0.4
        x, y, th, w_r, w_l = state
        w = [w_r, w_l]

        # Kanayama outer loop with the analytic reference derivative.
        e_x = math.cos(th) * (x_r - x) + math.sin(th) * (y_r - y)
        e_y = -math.sin(th) * (x_r - x) + math.cos(th) * (y_r - y)
        e_th = (th_r - th + math.pi) % (2 * math.pi) - math.pi
        v, om = mat_vec(wheel_map, w)
        v_d = v_r * math.cos(e_th) + k_x * e_x
        om_d = om_r + v_r * (k_y * e_y + k_th * math.sin(e_th))
        de_x = om * e_y - v + v_r * math.cos(e_th)
        de_y = -om * e_x + v_r * math.sin(e_th)
        de_th = om_r - om
        dv_d = -v_r * math.sin(e_th) * de_th + k_x * de_x
        dom_d = v_r * (k_y * de_y + k_th * math.cos(e_th) * de_th)
        w_d = mat_vec(wheel_map_inv, [v_d, om_d])
        w_d_dot = mat_vec(wheel_map_inv, [dv_d, dom_d])
        s = [w[0] - w_d[0], w[1] - w_d[1]]

        d_hat = None
        if controller in ("smc", "smc_ndo"):
            if controller == "smc_ndo":
                d_hat = [z[0] + c * w[0], z[1] + c * w[1]]
            estimate = d_hat or [0.0, 0.0]
            accel = [
                w_d_dot[i] - lam * s[i] - k_sw * clamp(s[i] / phi, -1, 1) - estimate[i]
                for i in range(2)
            ]
            unsat = mat_vec(m_n, accel)
            tau = [clamp(unsat[i] + b_w * w[i], -TORQUE_LIMIT, TORQUE_LIMIT) for i in range(2)]
            if controller == "smc_ndo":
                known = mat_vec(m_n_inv, [tau[i] - b_w * w[i] for i in range(2)])
                z = [beta * z[i] - (1 - beta) * (c * w[i] + known[i]) for i in range(2)]
        else:
            tau = [0.0, 0.0]
            for i in range(2):
                # spec §4: this period's e·T_s enters the candidate integral first; the output
                # uses the integral as accepted by conditional integration.
                e = -s[i]
                candidate = integral[i] + e * period_s
                u = k_p * e + k_i * candidate
                if -TORQUE_LIMIT <= u <= TORQUE_LIMIT or (u > TORQUE_LIMIT and e < 0) or (
                    u < -TORQUE_LIMIT and e > 0
                ):
                    integral[i] = candidate
                tau[i] = clamp(k_p * e + k_i * integral[i], -TORQUE_LIMIT, TORQUE_LIMIT)

        # Terrain of the actual position at the period start, held; one RK4 step, ZOH torque.
        angle = math.atan2(y - 2, x - 2) % (2 * math.pi)
        mu, c_v, sigma = REGIONS[min(int(angle // (2 * math.pi / 3)), 2)]
        n_k = noise[k]

        def derivative(st):
            th_, a_, b_ = st[2], st[3], st[4]
            ww = (a_, b_)
            force = [
                mu * normal_load * math.tanh(r * ww[i] / 0.01) + c_v * r * ww[i] + sigma * n_k[i]
                for i in range(2)
            ]
            w_dot = mat_vec(m_p_inv, [tau[i] - b_w * ww[i] - r * force[i] for i in range(2)])
            vv, oo = r * (a_ + b_) / 2, r * (a_ - b_) / b
            return [vv * math.cos(th_), vv * math.sin(th_), oo, w_dot[0], w_dot[1]]

        k1 = derivative(state)
        model = mat_vec(m_n_inv, [tau[i] - b_w * w[i] for i in range(2)])
        d_true = [k1[3] - model[0], k1[4] - model[1]]
        k2 = derivative([state[i] + period_s / 2 * k1[i] for i in range(5)])
        k3 = derivative([state[i] + period_s / 2 * k2[i] for i in range(5)])
        k4 = derivative([state[i] + period_s * k3[i] for i in range(5)])
        rows.append((t, math.hypot(x - x_r, y - y_r), tau, s, d_true, d_hat, (e_x, e_y, e_th)))
        state = [
            state[i] + period_s / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(5)
        ]
    return rows


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values))


def metrics(rows, period_s=1e-3, phi=0.1):
    """The metrics of the scenario that need no FFT (hf_u is left to the harness).

    phi is the t_conv threshold: the controller's own boundary layer Φ, and 0.1 rad/s (Table 2's Φ)
    for a PI (spec §5). Every controller compared here has 0.1 in the reference scenario.
    """
    k0 = next(k for k, row in enumerate(rows) if row[0] >= 5.0 - 1e-9)
    win = rows[k0:]
    dev = [row[1] for row in win]
    out = {
        "dev_rms": rms(dev),
        "dev_max": max(dev),
        "dev_max_all": max(row[1] for row in rows),
        "iae_ex": sum(abs(row[6][0]) for row in rows) * period_s,
        "iae_ey": sum(abs(row[6][1]) for row in rows) * period_s,
        "iae_eth": sum(abs(row[6][2]) for row in rows) * period_s,
        "tv_u": sum(
            abs(win[k + 1][2][i] - win[k][2][i]) for k in range(len(win) - 1) for i in range(2)
        )
        / (len(win) * period_s),
        "s_rms": rms([row[3][i] for row in win for i in range(2)]),
        "d_rms": rms([row[4][i] for row in win for i in range(2)]),
        "d_peak": max(abs(row[4][i]) for row in win for i in range(2)),
        "energy_u2": sum(row[2][0] ** 2 + row[2][1] ** 2 for row in rows) * period_s,
    }
    hold = int(round(1.0 / period_s))
    inside = [abs(row[3][0]) <= phi and abs(row[3][1]) <= phi for row in rows]
    run_len = 0
    for k in range(len(rows) - 1, -1, -1):  # run_len = length of the all-inside run starting at k
        run_len = run_len + 1 if inside[k] else 0
        if run_len >= hold:
            out["t_conv"] = rows[k][0]
    if rows[0][5] is not None:
        k1 = next(k for k, row in enumerate(rows) if row[0] >= 1.0 - 1e-9)
        out["ndo_rms"] = rms([row[4][i] - row[5][i] for row in rows[k1:] for i in range(2)])
    return out


# Relative tolerances. The harness runs the controllers in f32 and this file in f64: pose and
# disturbance metrics agree to well under 1 %, but the torque total variation sums the f32
# rounding of every wheel-speed sample (≈ 1e-6 rad/s × the gains' 145 s⁻¹ per step), which moves it
# by up to 1.5 %; t_conv is a threshold crossing and is compared to one control period.
TOLERANCE = {"tv_u": 0.03}
DEFAULT_TOLERANCE = 0.01
# pid_fwd runs saturated half the time in a limit cycle: the f32 rounding alone moves its metrics
# by about 10 %, so no independent implementation can reproduce them to 1 %. It is not compared.
CONTROLLERS = ["pid", "smc", "smc_ndo"]


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        harness = json.load(f)
    failures = 0
    for preset in WHEEL_RADIUS:
        for controller in CONTROLLERS:
            theirs = harness.get(preset, {}).get(controller)
            if theirs is None:
                print(f"FAIL {preset}/{controller}: not in {argv[1]}")
                failures += 1
                continue
            ours = metrics(run(preset, controller))
            for name, value in sorted(ours.items()):
                other = theirs.get(name)
                if name == "t_conv":
                    ok = other is not None and abs(other - value) <= 1.5e-3
                    rel = float("nan") if other is None else abs(other - value)
                else:
                    tol = TOLERANCE.get(name, DEFAULT_TOLERANCE)
                    rel = abs(other - value) / abs(value) if other is not None else float("inf")
                    ok = rel <= tol
                failures += 0 if ok else 1
                mark = "ok  " if ok else "FAIL"
                print(f"{mark} {preset:<13} {controller:<8} {name:<11} reference {value:<12.6g}"
                      f" harness {other if other is None else format(other, '<12.6g')} Δ {rel:.2g}")
    print(f"crosscheck: {failures} mismatches")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
