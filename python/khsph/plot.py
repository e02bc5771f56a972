"""Plot helpers (matplotlib is optional: imported only here).

plot_snapshot: particles coloured by phase and velocity vectors, as in the
paper's Fig. 2.  plot_amplitude: an amplitude history with the linear-theory
line of the seed's linear response (the fit models of khsph.FIT_MODELS).
"""

import numpy as np


def _plt():
    try:
        import matplotlib
        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("khsph.plot needs matplotlib: pip install matplotlib") from e
    return plt


def _fields(source):
    """(x, y, vx, vy, phase, t_star) from a Snapshot or a System (copies)."""
    if hasattr(source, "setup_khi"):  # a System
        get = lambda n: source.field(n, copy=True)  # noqa: E731
    else:
        get = source.field
    return get("x"), get("y"), get("vx"), get("vy"), get("phase"), source.t_star


def plot_snapshot(source, path=None, vectors=True, ax=None, every=1):
    """Particles coloured by phase (left) and, with vectors=True, velocity
    vectors (right).  source: a System or Snapshot.  Saves to path if given;
    returns the figure."""
    plt = _plt()
    x, y, vx, vy, phase, ts = _fields(source)
    if ax is None:
        fig, axes = plt.subplots(1, 2 if vectors else 1, figsize=(9 if vectors else 4.5, 4.2),
                                 squeeze=False)
        axes = axes[0]
    else:
        axes, fig = [ax], ax.figure
    heavy = phase == 2
    a = axes[0]
    size = max(0.5, 2.0e4 / x.size)
    a.scatter(x[~heavy], y[~heavy], s=size, c="#4a90d9", linewidths=0, label="phase 1 (light)")
    a.scatter(x[heavy], y[heavy], s=size, c="#d9534f", linewidths=0, label="phase 2 (heavy)")
    a.set_title(f"particles, t* = {ts:.2f}")
    if vectors and len(axes) > 1:
        b = axes[1]
        k = slice(None, None, max(1, int(every)))
        b.quiver(x[k], y[k], vx[k], vy[k], np.where(heavy[k], 1.0, 0.0), cmap="coolwarm",
                 scale=12, width=0.003)
        b.set_title(f"velocity, t* = {ts:.2f}")
    for a in axes:
        a.set_xlim(0, max(1.0, float(x.max())))
        a.set_ylim(0, max(1.0, float(y.max())))
        a.set_aspect("equal")
        a.set_xlabel("x [m]")
    axes[0].set_ylabel("y [m]")
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=110)
    return fig


def _theory_line(t, model, growth, zeta0, g0):
    """The linear response of each start at rate `growth`: zeta0 cosh(G t*)
    (displacement), zeta0 e^{G t*} (eigenmode), zeta0 (G0/G) sinh(G t*) (the
    flow seed, which starts flat at the speed zeta0 G0)."""
    if model == "exp":
        return zeta0 * np.exp(growth * t)
    if model == "sinh":
        if g0 is None:
            raise ValueError("model 'sinh' needs g0, the rate without gravity and surface "
                             "tension (khsph.growth_rate(density_ratio, 0))")
        return zeta0 * g0 / growth * np.sinh(growth * t)
    return zeta0 * np.cosh(growth * t)


def plot_amplitude(t_star, amplitude, growth=None, zeta0=None, path=None, ax=None,
                   label="SPH", model="cosh", g0=None):
    """Amplitude history (log scale) with the linear-theory line of rate
    `growth` for the seed's model ("cosh", "exp" or "sinh"; zeta0 defaults to
    the first amplitude, "sinh" needs g0).  Saves to path if given; returns
    the figure."""
    plt = _plt()
    t = np.asarray(t_star, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.5, 4))
    else:
        fig = ax.figure
    # the flow seed starts flat: its zeta(0) is round-off, of no use on a log scale
    keep = a > 1e-9 * a.max() if a.size else a > 0
    ax.semilogy(t[keep], a[keep], "o", ms=3, label=label)
    if growth is not None and growth > 0:
        z0 = a[0] if zeta0 is None else zeta0
        line = _theory_line(t, model, growth, z0, g0)
        ax.semilogy(t[line > 0], line[line > 0], "-", label=f"linear theory, G_e = {growth:.3f}")
    ax.set_xlabel("t*")
    ax.set_ylabel("amplitude [m]")
    ax.legend()
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=110)
    return fig
