"""libkhsph from Python: SPH simulation of the two-phase Kelvin-Helmholtz
instability (Shadloo & Yildiz), through ctypes.

    import khsph
    with khsph.System(nx=60, density_ratio=2, ri_carrier="gravity", richardson=0.3) as s:
        s.setup_khi()
        s.advance(t_star=1.0)
        g = s.growth()                 # the library's measured rate (preset growth_rate)
        print(g["rate"], g["theory"])

The library is the file KHSPH_LIBRARY names where it is set (and only that
file); else the first of this checkout's build*/lib folders, the copy bundled in
the installed package and the system library path that has one.
"""

from ._lib import Error, path as library_path, version_string as _vs
from .core import (DIAGNOSTICS, FIELDS, FIT_MODELS, GROWTH_FLAGS, GROWTH_ITEMS, HISTORY_COLUMNS,
                   PARAM_FLAGS, SOURCES, STATUS, STOPS, TIMERS, FieldView, Snapshot,
                   StaleFieldError, System, dye_amplitude, dye_mixing_thickness, fit_growth,
                   growth_eq22, growth_rate, mixing_thickness, omega, parameters, richardson)

__version__ = _vs().decode()

__all__ = ["Error", "StaleFieldError", "System", "Snapshot", "FieldView", "parameters",
           "growth_rate", "omega", "richardson", "fit_growth", "growth_eq22", "mixing_thickness",
           "dye_amplitude", "dye_mixing_thickness",
           "FIELDS", "DIAGNOSTICS",
           "TIMERS", "STATUS", "PARAM_FLAGS", "SOURCES", "FIT_MODELS", "STOPS",
           "HISTORY_COLUMNS", "GROWTH_ITEMS", "GROWTH_FLAGS", "library_path", "__version__"]
