"""Writes the seed corpus in this folder (see README.md for the byte format).

Run from anywhere: python3 fuzz/seeds/make_seeds.py
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def sig(x, scale):
    """A plausible signal: tag 0, then round(x/scale·32768) as little-endian i16."""
    v = max(-32768, min(32767, round(x / scale * 32768)))
    return bytes([0]) + struct.pack("<h", v)


def raw(x):
    """Any f32 bit pattern: tag 255, then the f32."""
    return bytes([255]) + struct.pack("<f", x)


def default_param():
    return bytes([0])


def raw_param(x):
    return bytes([255]) + struct.pack("<f", x)


ROBOT = default_param() * 10  # mass … viscous friction, 2 torque minima, 2 maxima
SMC = default_param() * 3 + bytes([0])  # λ, K, Φ, boundary-layer law
OBS = default_param() + bytes([0])  # l, exact discretisation


def wheels(r, l, scale):
    return sig(r, scale) + sig(l, scale)


def step(w, w_ref, w_ref_dot, bad=None):
    out = bytes([0])  # op < 240: a step
    vals = [(w[0], 40), (w[1], 40), (w_ref[0], 40), (w_ref[1], 40), (w_ref_dot[0], 400), (w_ref_dot[1], 400)]
    for i, (x, scale) in enumerate(vals):
        out += raw(bad) if bad is not None and i == 0 else sig(x, scale)
    return out


def tracking(n, glitch_at=None):
    out = b""
    for k in range(n):
        t = k * 1e-3
        w = (16.0 + 0.1 * math.sin(7 * t), 15.8)
        out += step(w, (16.2, 15.75), (1.5, -0.7), float("nan") if k == glitch_at else None)
    return out


def write(target, name, data):
    os.makedirs(os.path.join(HERE, target), exist_ok=True)
    with open(os.path.join(HERE, target, name), "wb") as f:
        f.write(data)


def velocity():
    # head: bits 0-1 law (0 SMC f32, 1 SMC I16F16, 2 PI f32, 3 PI I16F16), 0x10 custom
    # limits, 0x20 no observer. Then robot, period, then per law.
    smc_tail = SMC + OBS + OBS + wheels(16.0, 15.8, 40)
    write("velocity_steps", "smc_ndo_f32_tracking", bytes([0]) + ROBOT + default_param() + smc_tail + tracking(64))
    write("velocity_steps", "smc_ndo_fixed_glitch", bytes([1]) + ROBOT + default_param() + smc_tail + tracking(64, glitch_at=20))
    write("velocity_steps", "smc_plain_f32_reset_retune",
          bytes([0x20]) + ROBOT + default_param() + SMC + OBS + wheels(16.0, 15.8, 40)
          + tracking(16) + bytes([240]) + wheels(0.0, 0.0, 40) + tracking(16) + bytes([248]) + wheels(16.0, 15.8, 40) + tracking(16))
    limits = default_param() * 3
    write("velocity_steps", "smc_ndo_f32_limits_retune",
          bytes([0x10]) + ROBOT + default_param() + limits + SMC + OBS + bytes([200]) + struct.pack("<H", 32768) + bytes([0])
          + wheels(16.0, 15.8, 40) + tracking(20) + bytes([250]) + wheels(16.0, 15.8, 40) + tracking(20, glitch_at=5))
    pi_tail = default_param() * 2 + wheels(0.5, -0.5, 3)
    write("velocity_steps", "pi_f32_tracking", bytes([2]) + ROBOT + default_param() + pi_tail + tracking(64, glitch_at=30))
    write("velocity_steps", "pi_fixed_tracking", bytes([3]) + ROBOT + default_param() + pi_tail + tracking(64))


def outer():
    out = bytes([0]) + ROBOT + default_param() * 3
    for k in range(64):
        t = k * 1e-3
        ref = [2 + 2 * math.cos(0.4 * t), 2 + 2 * math.sin(0.4 * t), 0.4 * t + math.pi / 2, 0.8, 0.4]
        pose = [ref[0] + 0.01, ref[1] - 0.01, ref[2] + 0.02]
        scales = [20, 20, 2000, 2, 2, 20, 20, 2000]
        for x, s in zip(ref + pose, scales):
            out += sig(x, s)
        out += wheels(16.2, 15.8, 40)
    write("outer_loop", "circle", out)
    bad = bytes([1]) + ROBOT + default_param() * 3 + default_param() * 5
    bad += raw(float("nan")) + sig(2.0, 20) * 4 + sig(4.0, 20) + sig(2.0, 20) + sig(1.5, 2000) + wheels(0, 0, 40)
    write("outer_loop", "nan_reference_with_limits", bad)


def builders():
    paper = ROBOT + default_param() + SMC + OBS + default_param() * 2 + default_param() + default_param() * 3 + default_param() * 3 + default_param() * 5
    write("builders", "paper", paper)
    write("builders", "negative_mass", raw_param(-1.0) + paper[1:])
    write("builders", "nan_period", ROBOT + raw_param(float("nan")) + paper[len(ROBOT) + 1:])
    # Forward Euler at l·T_s = 2 (unstable, must be rejected).
    write("builders", "euler_unstable", ROBOT + default_param() + SMC + raw_param(2000.0) + bytes([1]) + paper[len(ROBOT) + 1 + len(SMC) + len(OBS):])


def plant():
    docs = {
        "empty.toml": "",
        "paper_table.toml": '[robot]\npreset = "paper-table"\nmass = 16.0\nmass_factor = 1.0\n',
        "motor.toml": "[motor]\nresistance = 1.0\n",
        "encoder.toml": "[sensor.encoder]\ncounts_per_rev = 1024\n",
        "bad_mass.toml": "[robot]\nmass = -1.0\n",
        "unknown_field.toml": "[robot]\nmass = 15.0\nmasss = 1.0\n",
        "seed.toml": "seed = 1\n[robot]\ntorque_limit = 2.0\n",
    }
    for name, text in docs.items():
        write("plant_config", name, text.encode())


velocity()
outer()
builders()
plant()
