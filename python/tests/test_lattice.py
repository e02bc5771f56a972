"""The square particle lattice under a uniform pressure: where the method fails.

Theory (docs/method.md, "The lattice under pressure"): linearise the
number-density scheme (psi_i = sum_j W_ij, p = p0 + c^2 (m psi - rho0), the
pair force (p_i/psi_i^2 + p_j/psi_j^2) grad W) about a square lattice of
spacing dx at rest under a force pressure p0.  A displacement U e^{i k.R} then
obeys d^2U/dt^2 = -K U with

    K = ((c^2 - 2 p0/rho0) / psi0^2) g g^T + (2 p0 / (rho0 psi0)) M,
    g = sum_R grad W(R) sin(k.R),   M = sum_R HessW(R) (1 - cos(k.R)),

sums over the lattice vectors R != 0.  A transverse wave (U perpendicular to
k, so g.U = 0) has omega^2 = (2 p0 / (rho0 psi0)) U.M.U: its sign is the
kernel's and h/dx's, not the pressure's size.  For the quintic spline at
h = dx, M_yy < 0 at k = (pi/dx, 0), so a zigzag of columns moving up and down
grows at sigma = sqrt(-omega^2) ~ 0.1 sqrt(p0/rho0)/dx; at h = 1.2 dx it is a
stable oscillation.  Each test starts the zigzag from rest with the walls'
lowest vertical shape, sin(pi y/H), and compares the library's amplitude
with the linear theory's cosh(sigma t) (or cos(omega t)).
"""
import math

import numpy as np
import pytest

import khsph


def quintic(q):
    """The quintic spline of khsph (support 3h), in units of 1/h^2."""
    a = np.clip(3.0 - q, 0.0, None)
    b = np.clip(2.0 - q, 0.0, None)
    c = np.clip(1.0 - q, 0.0, None)
    return 7.0 / (478.0 * math.pi) * (a ** 5 - 6.0 * b ** 5 + 15.0 * c ** 5)


def wendland2(q):
    """The Wendland C2 kernel (support 2h), in units of 1/h^2."""
    a = np.clip(1.0 - 0.5 * q, 0.0, None)
    return 7.0 / (4.0 * math.pi) * a ** 4 * (2.0 * q + 1.0)


def shift_rate(beta, velocity, dx, k):
    """The damping rate gamma of the transverse zigzag U_y e^{ik.R} under
    particle shifting (khsph.h): dU/dt = -D_s M_s U / psi0 with D_s = beta h
    U, M_s = sum_R d2W_s/dy2 (1 - cos k.R) for the Wendland C2 kernel of
    support 1.95 dx and psi0 the quintic's lattice sum, at h = dx."""
    n = 5
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    keep = (i != 0) | (j != 0)
    X, Y = (i[keep] * dx).astype(float), (j[keep] * dx).astype(float)
    hs = 0.975 * dx

    def ws(x, y):
        return wendland2(np.hypot(x, y) / hs) / hs ** 2

    e = 1e-4 * dx
    wyy = (ws(X, Y + e) - 2 * ws(X, Y) + ws(X, Y - e)) / e ** 2
    m = (wyy * (1.0 - np.cos(k[0] * X + k[1] * Y))).sum()
    psi0 = (quintic(np.hypot(X, Y) / dx) / dx ** 2).sum() + quintic(0.0) / dx ** 2
    return beta * dx * velocity * m / psi0


def omega2(h_over_dx, p0_over_rho0, c, dx, k):
    """The eigenvalues of K (above) for the wave vector k, smallest first."""
    n = 5
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    keep = (i != 0) | (j != 0)
    X, Y = (i[keep] * dx).astype(float), (j[keep] * dx).astype(float)
    h = h_over_dx * dx

    def w(x, y):
        return quintic(np.hypot(x, y) / h) / h ** 2

    e = 1e-4 * dx  # central differences of W: the kernel is C^4 away from r = 0
    wx = (w(X + e, Y) - w(X - e, Y)) / (2 * e)
    wy = (w(X, Y + e) - w(X, Y - e)) / (2 * e)
    wxx = (w(X + e, Y) - 2 * w(X, Y) + w(X - e, Y)) / e ** 2
    wyy = (w(X, Y + e) - 2 * w(X, Y) + w(X, Y - e)) / e ** 2
    wxy = (w(X + e, Y + e) - w(X + e, Y - e) - w(X - e, Y + e) + w(X - e, Y - e)) / (4 * e * e)
    psi0 = w(X, Y).sum() + quintic(0.0) / h ** 2
    phase = k[0] * X + k[1] * Y
    s, one = np.sin(phase), 1.0 - np.cos(phase)
    g = np.array([(wx * s).sum(), (wy * s).sum()])
    m = np.array([[(wxx * one).sum(), (wxy * one).sum()], [(wxy * one).sum(), (wyy * one).sum()]])
    t = 2.0 * p0_over_rho0 / psi0
    K = (c * c - 2.0 * p0_over_rho0) / psi0 ** 2 * np.outer(g, g) + t * m
    return np.linalg.eigvalsh(K)


# 40 x 320 particles in a box 1 m wide and 8 m tall, c = 10 m/s: the walls'
# lowest vertical shape sin(pi y / H) is then nearly the lattice's k_y = 0
NX, HEIGHT, C = 40, 8.0, 10.0


def zigzag(h_over_dx, background, steps=2400, samples=10, amp=1e-6, shifting=0.0):
    """The library's zigzag amplitude / (amp dx) over time, from rest."""
    dx = 1.0 / NX
    s = khsph.System(nx=NX, height=HEIGHT, density_ratio=1, richardson=0, ri_carrier="gravity",
                     h_over_dx=h_over_dx, sound_speed=C, background_pressure_rule="scaled",
                     background_pressure=background, hydrostatic_reference="none", alpha=0,
                     xsph_epsilon=0, shear_thickness=0, sample_every=0, stop_amplitude=0,
                     stop_roughness=0, shifting=shifting, threads=2)
    gx = (np.arange(NX) + 0.5) * dx
    gy = (np.arange(int(round(HEIGHT / dx))) + 0.5) * dx
    X, Y = [a.ravel() for a in np.meshgrid(gx, gy, indexing="xy")]
    col = np.rint(X / dx - 0.5)
    z = amp * dx * (-1.0) ** col * np.sin(math.pi * Y / HEIGHT)
    s.set_particles(X, Y + z, 0 * X, 0 * X, np.where(Y < HEIGHT / 2, 2, 1))
    ids = np.asarray(s.field("id", copy=True)).astype(int)
    x1, y1 = np.asarray(s.field("x", copy=True)), np.asarray(s.field("y", copy=True))
    sign = np.empty(ids.size)
    sign[ids] = (-1.0) ** np.rint(x1 / dx - 0.5)
    home = np.empty(ids.size)
    home[ids] = (np.rint(y1 / dx - 0.5) + 0.5) * dx
    t, a = [], []
    for n in range(samples + 1):
        i = np.asarray(s.field("id")).astype(int)
        y = np.asarray(s.field("y"))
        # the zigzag's projection: 2 <sign (y - home) sin(pi home / H)> / (amp dx)
        a.append(2.0 * np.mean(sign[i] * (y - home[i]) * np.sin(math.pi * home[i] / HEIGHT)) / (amp * dx))
        t.append(s.time)
        if n < samples:
            s.step(steps // samples)
    return np.array(t), np.array(a)


def test_lattice_theory_signs():
    """The theory's own checks: no pressure, no growth; the longitudinal wave
    is the sound (omega^2 > 0); the quintic's transverse zigzag is unstable
    at h = dx and 1.1 dx, stable at 1.2 dx and 1.3 dx."""
    dx, k = 0.01, (math.pi / 0.01, 0.0)
    assert omega2(1.0, 0.0, C, dx, k).min() == pytest.approx(0.0, abs=1e-6 * C ** 2 / dx ** 2)
    for h in (1.0, 1.1):
        assert omega2(h, 1.0, C, dx, k).min() < 0.0
    for h in (1.2, 1.3):
        assert omega2(h, 1.0, C, dx, k).min() > 0.0
    assert omega2(1.0, 1.0, C, dx, (math.pi / (4 * dx), 0.0)).max() > 0.0


@pytest.mark.parametrize("background", [0.01, 0.0025])
def test_zigzag_grows_at_h_dx(background):
    """At h = dx and p0 = background rho c^2 the zigzag grows as cosh(sigma t)
    with sigma from the lattice theory for the walls' k = (pi/dx, pi/H):
    within 10 % at t = 1.5 s (sigma t = 5.9 and 2.9).  The tolerance is the
    theory's k_y term: the library grows faster than it where k_y dx is
    larger (by 2 % and 8 % here, k_y dx = pi/320; by 9 % and 42 % at pi/160,
    and 28 % and 200 % at pi/100 in a unit box), so the wall-bounded mode
    departs from the periodic lattice's there; at k_y -> 0 the two agree."""
    dx = 1.0 / NX
    sigma = math.sqrt(-omega2(1.0, background * C * C, C, dx, (math.pi / dx, math.pi / HEIGHT)).min())
    t, a = zigzag(1.0, background)
    theory = np.cosh(sigma * t)
    assert a[0] == pytest.approx(1.0, rel=1e-3)
    assert a[-1] > 3.0  # it grows
    assert a[-1] / theory[-1] == pytest.approx(1.0, rel=0.10)


def test_zigzag_stable_at_1_2_dx():
    """At h = 1.2 dx the same zigzag under the larger pressure is a stable
    wave: |a| stays at most 1 (its start) within 2 %, where at h = dx it grows
    past 3 in the same time (test above)."""
    t, a = zigzag(1.2, 0.01)
    assert np.abs(a).max() <= 1.02


def test_shifting_damps_the_zigzag():
    """Particle shifting (shifting = 5, khsph.h) at h = dx under the larger
    pressure.  With the shift's damping gamma (shift_rate) the zigzag obeys
    dU/dt = V - gamma U, dV/dt = sigma^2 U, so from rest U = (lam e^{lam t}
    - mu e^{mu t}) / (lam - mu) with lam, mu = (-gamma +- sqrt(gamma^2 +
    4 sigma^2)) / 2: it falls at first at about gamma (8.8 s^-1) and then
    grows at lam = 1.49 s^-1 instead of sigma = 3.92.  Checked: the
    amplitude at t = 0.075 s within 5 % of that U (0.545), the growth from
    t = 0.75 to 1.5 s within 10 % of lam (the zigzag test's tolerance above,
    whose k_y term the shift's sum shares), and the amplitude at 1.5 s under
    a tenth of the unshifted run's (182)."""
    dx = 1.0 / NX
    k = (math.pi / dx, math.pi / HEIGHT)
    sigma2 = -omega2(1.0, 0.01 * C * C, C, dx, k).min()
    gamma = shift_rate(5.0, 0.5, dx, k)
    lam = 0.5 * (math.sqrt(gamma * gamma + 4.0 * sigma2) - gamma)
    mu = -gamma - lam
    t, a = zigzag(1.0, 0.01, samples=20, shifting=5.0)
    early = (lam * math.exp(lam * t[1]) - mu * math.exp(mu * t[1])) / (lam - mu)
    assert a[1] == pytest.approx(early, rel=0.05)
    late = math.log(a[-1] / a[10]) / (t[-1] - t[10])
    assert late == pytest.approx(lam, rel=0.10)
    t0, a0 = zigzag(1.0, 0.01)
    assert a[-1] < 0.1 * a0[-1]
