#!/usr/bin/env python3
"""Component checks: scenes that are not the KHI, each built through the
library's own particle input (khsph.System.set_particles or the KHI lattice
with the shear switched off) and each with only the physics it needs.

    PYTHONPATH=python python3 scripts/components.py NAME [--nx N] [--threads T] [--json PATH]

NAME is one of:
  rest            two layers at rest under gravity (density ratio 2, g = 2 m/s^2, flat
                  interface, 1 s): max |v| against sqrt(g H) and the mid-layer pressures
                  against the hydrostatic ones (docs/theory.md, "Checks of the pieces").
  wave_gravity    shear-free interfacial gravity wave (U = 0, zeta0 = 0.03 H, g = 2 m/s^2,
                  density ratio 2): period from the first zero of the standing wave against
                  w^2 = k g (rho2 - rho1) / (rho1 coth k h1 + rho2 coth k h2).
  wave_capillary  the same with surface tension only (sigma = 20 N/m, g = 0):
                  w^2 = sigma k^3 / (rho1 coth k h1 + rho2 coth k h2); started from the
                  lattice displaced with the interface (no staircase of switched phases) and
                  with h = 1.6 dx.
  laplace         a resting 2D drop (R = 0.2 m, sigma = 1 N/m, equal densities, 6 s):
                  pressure jump against sigma / R.  Its ringing (the n = 2 shape mode's period
                  is 10 s) is damped by a fixed kinematic viscosity nu = alpha h c / 8 =
                  0.0125 m^2/s, i.e. alpha = 2 nx / 40: with alpha fixed at 2 the damping falls
                  with h and at nx = 150 the drop is still ringing at 6 s (-17 %; -2 % at 18 s).
  drop            an oscillating 2D drop, mode n = 2 (R = 0.15 m, sigma = 1 N/m, equal
                  densities, alpha = 0.1), started with the mode's potential-flow velocity
                  (v = 2A (x, -y) inside, A = 0.02 / s): period from the first return of the
                  shape moment <x^2 - y^2> to zero (half a period) against
                  w^2 = n (n^2 - 1) sigma / ((rho_in + rho_out) R^3).

The result (a JSON object: name, nx, measured, theory, ratio, error, unit, wall_seconds,
note) is printed and, with --json, written to PATH.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "python"))
import khsph  # noqa: E402

K = 2.0 * math.pi  # the box's first mode, L = 1


def _lattice(nx):
    i = np.arange(nx * nx)
    return (i % nx + 0.5) / nx, (i // nx + 0.5) / nx


def rest(nx, threads):
    g = 2.0
    with khsph.System(scheme="paper", nx=nx, density_ratio=2, velocity=0.0, zeta0=0.0,
                      gravity=g, threads=threads) as s:
        s.setup_khi()
        s.advance(t=1.0)
        v = np.hypot(s.field("vx", copy=True), s.field("vy", copy=True)).max()
        y, p = s.field("y", copy=True), s.field("pressure", copy=True)
    # hydrostatic slopes: the pressure difference between the layers' mid-depths
    up = np.abs(y - 0.75) < 1.0 / nx
    lo = np.abs(y - 0.25) < 1.0 / nx
    dp = p[lo].mean() - p[up].mean()
    theory = g * (1000.0 * 0.25 + 2000.0 * 0.25)
    return dict(measured=dp, theory=theory, unit="Pa",
                max_speed_over_sqrt_gH=v / math.sqrt(g),
                note="pressure difference between the layers' mid-depths (y = 0.25, 0.75) "
                     "after 1 s against rho2 g H/4 + rho1 g H/4; max_speed_over_sqrt_gH is "
                     "the largest particle speed over sqrt(g H)")


def _first_zero(ts, a):
    """Time of the first minimum of |zeta| (parabola through the smallest sample)."""
    a = np.asarray(a)
    im = int(np.argmin(a[1:-1])) + 1
    a0, a1, a2 = a[im - 1], a[im], a[im + 1]
    h = ts[im + 1] - ts[im]
    return ts[im] + 0.5 * h * (a0 - a2) / (a0 - 2 * a1 + a2), a1 / a[0]


def _conforming_lattice(nx, zeta0):
    """The lattice displaced with the interface: y -> y + zeta0 H sin(k x) (1 - |2y/H - 1|),
    phases by the lattice row (heavy below H/2): the interface lies between two rows of
    particles all along the wave, with no staircase of switched phases."""
    x, y = _lattice(nx)
    phase = np.where(y < 0.5, 2, 1).astype(np.int32)
    y = y + zeta0 * np.sin(K * x) * (1.0 - np.abs(2.0 * y - 1.0))
    return x, y, phase


def _wave(nx, threads, g, sigma, conforming=False, **params):
    rho1, rho2 = 1000.0, 2000.0
    coth = 1.0 / math.tanh(K * 0.5)
    w2 = K * (g * (rho2 - rho1) + sigma * K * K) / (rho1 * coth + rho2 * coth)
    T = 2 * math.pi / math.sqrt(w2)
    with khsph.System(scheme="paper", nx=nx, density_ratio=2, velocity=0.0, gravity=g,
                      sigma=sigma, sample_every=5, threads=threads, **params) as s:
        if conforming:
            # at rest, so the library scales c as the KHI set-up does with U = 0 (khsph.h)
            x, y, phase = _conforming_lattice(nx, s.get("zeta0"))
            zero = np.zeros_like(x)
            s.set_particles(x, y, zero, zero, phase)
        else:
            s.setup_khi()
        # the library's amplitude history, sampled every 5 steps (sample_every)
        dipped = False  # fell below half its start: the first minimum is near
        while s.time < 0.6 * T:
            amp = s.history("amplitude")
            # past the minimum: back above half the start (t = T/3 in theory, where
            # |cos w t| = 1/2 again); the rest of the run up to 0.6 T cannot hold a
            # smaller sample of a standing wave, so stopping leaves the result unchanged
            dipped = dipped or amp[-1] < 0.5 * amp[0]
            if dipped and amp[-1] >= 0.5 * amp[0]:
                break
            s.step(5)
        h = s.history()
        keep = h["t"] < 0.6 * T
        ts, amp = h["t"][keep], h["amplitude"][keep]
    tq, depth = _first_zero(np.array(ts), amp)
    return dict(measured=4 * tq, theory=T, unit="s", min_over_initial=depth,
                note="period = 4 x the time of the first minimum of the first-mode amplitude "
                     "|zeta0 cos w t| (parabola through the smallest sample)")


def wave_gravity(nx, threads):
    return _wave(nx, threads, 2.0, 0.0)


def wave_capillary(nx, threads):
    # the paper's start switches phases along the sine, a staircase whose particle-scale
    # curvature drives the surface force out of balance: at nx 150 the run fails by the
    # density bound at t = 0.49 s even from the conforming start with h = dx
    # (docs/STABILITY.md); the conforming start with h = 1.6 dx runs past the first minimum
    return _wave(nx, threads, 0.0, 20.0, conforming=True, h_over_dx=1.6)


def _drop_system(nx, threads, R, sigma, alpha, vel):
    x, y = _lattice(nx)
    xr, yr = x - 0.5, y - 0.5
    r2 = xr * xr + yr * yr
    inside = r2 < R * R
    phase = np.where(inside, 2, 1).astype(np.int32)
    vx, vy = np.zeros_like(x), np.zeros_like(x)
    if vel:
        # n = 2 potential flow: phi = A r^2 cos 2theta inside, -A R^4 cos 2theta / r^2 outside
        A = vel
        vx = np.where(inside, 2 * A * xr, 0.0)
        vy = np.where(inside, -2 * A * yr, 0.0)
        out = ~inside
        # grad of -A R^4 (x^2 - y^2) / r^4
        r2o, xo, yo = r2[out], xr[out], yr[out]
        vx[out] = -A * R ** 4 * (2 * xo / r2o ** 2 - 4 * xo * (xo * xo - yo * yo) / r2o ** 3)
        vy[out] = -A * R ** 4 * (-2 * yo / r2o ** 2 - 4 * yo * (xo * xo - yo * yo) / r2o ** 3)
    s = khsph.System(scheme="paper", nx=nx, density_ratio=1.0, sigma=sigma, alpha=alpha,
                     threads=threads, sound_speed=2.0, background_pressure=0.01)
    s.set_particles(x, y, vx, vy, phase)
    return s


def laplace(nx, threads):
    R, sigma = 0.2, 1.0
    s = _drop_system(nx, threads, R, sigma, 2.0 * nx / 40.0, 0.0)  # nu fixed, see the docstring
    with s:
        s.advance(t=6.0)
        x, y, p = (s.field(n, copy=True) for n in ("x", "y", "pressure"))
    r = np.hypot(x - 0.5, y - 0.5)
    dp = p[r < 0.5 * R].mean() - p[(r > 1.5 * R) & (r < 0.45)].mean()
    return dict(measured=dp, theory=sigma / R, unit="Pa",
                note="mean pressure in r < R/2 minus mean in 1.5 R < r < 0.45 m after 6 s")


def drop(nx, threads):
    R, sigma, n = 0.15, 1.0, 2
    w = math.sqrt(n * (n * n - 1) * sigma / (2000.0 * R ** 3))
    T = 2 * math.pi / w
    s = _drop_system(nx, threads, R, sigma, 0.1, 0.02)
    ts, q = [], []
    top = 0  # index of the largest q so far (the first, as np.argmax below)
    with s:
        while s.time < 0.75 * T:
            x, y, ph = (s.field(k, copy=True) for k in ("x", "y", "phase"))
            d = ph == 2
            xc, yc = x[d].mean(), y[d].mean()
            ts.append(s.time)
            q.append(np.mean((x[d] - xc) ** 2 - (y[d] - yc) ** 2))
            # back to its start after its maximum (half a period, t = T/2 in theory): what
            # the measure below reads is complete, and later samples up to 0.75 T (q < 0
            # there) cannot move it
            if q[-1] > q[top]:
                top = len(q) - 1
            if top > 0 and len(q) - 1 > top and q[-1] - q[0] <= 0.0:
                break
            s.step(4)
    ts, q = np.array(ts), np.array(q) - q[0]
    top = int(np.argmax(q))
    after = np.nonzero(q[top:] <= 0.0)[0]
    if top == 0 or after.size == 0:
        return dict(measured=float("nan"), theory=T, unit="s",
                    note="the shape moment did not return to zero within 0.75 T")
    k = top + after[0]
    tz = ts[k - 1] + (ts[k] - ts[k - 1]) * q[k - 1] / (q[k - 1] - q[k])
    return dict(measured=2 * tz, theory=T, unit="s",
                note="period = 2 x the first return of <x^2 - y^2> (drop particles, about "
                     "the drop's centre) to its initial value, linear interpolation")


CHECKS = dict(rest=rest, wave_gravity=wave_gravity, wave_capillary=wave_capillary,
              laplace=laplace, drop=drop)


def run(name, nx, threads=1):
    t0 = time.time()
    out = CHECKS[name](nx, threads)
    out.update(name=name, nx=nx, wall_seconds=round(time.time() - t0, 2))
    m, t = out["measured"], out["theory"]
    out["ratio"] = m / t if t else float("nan")
    out["error"] = abs(m / t - 1.0) if t else float("nan")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("name", choices=sorted(CHECKS))
    ap.add_argument("--nx", type=int, default=40)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json")
    a = ap.parse_args()
    res = run(a.name, a.nx, a.threads)
    text = json.dumps(res, indent=1)
    print(text)
    if a.json:
        tmp = a.json + ".tmp"
        with open(tmp, "w") as f:
            f.write(text + "\n")
        os.replace(tmp, a.json)


if __name__ == "__main__":
    main()
