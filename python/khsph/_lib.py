"""Loading libkhsph and declaring its C functions (once each, with argtypes,
restype and an errcheck that raises :class:`khsph.Error`)."""

import ctypes
import ctypes.util
import importlib.resources
import os
import pathlib

import numpy as np

SUPPORTED_MAJOR = 0


class Error(Exception):
    """A libkhsph call failed.

    Attributes: ``code`` (the negative KHSPH_ERR_* value), ``name`` (e.g.
    ``"KHSPH_ERR_RANGE"``), ``text`` (khsph_strerror) and ``message`` (the
    handle's message: what exactly was wrong)."""

    def __init__(self, code, name, text, message):
        self.code, self.name, self.text, self.message = code, name, text, message
        super().__init__(f"{name}: {message or text}")


def _candidates():
    """Where libkhsph is looked for: KHSPH_LIBRARY alone where it is set (a
    developer's override: nothing else is tried, so a wrong path is an error
    rather than another build loaded in its place); else, in order, the build
    folders of the checkout this package sits in (when it is imported from a
    source tree), the copy bundled inside the installed package (pip install
    .), then the system's library path."""
    env = os.environ.get("KHSPH_LIBRARY")
    if env:
        yield "environment variable KHSPH_LIBRARY", env
        return
    root = pathlib.Path(__file__).resolve().parents[2]
    if (root / "meson.build").exists() and (root / "include" / "khsph.h").exists():
        for build in sorted(root.glob("build*")):
            for name in ("libkhsph.so", "libkhsph.dylib", "khsph.dll"):
                yield f"build folder {build}", str(build / "lib" / name)
    bundled = importlib.resources.files(__package__)
    for name in ("libkhsph.so", "libkhsph.dylib", "khsph.dll"):
        yield "the installed package", str(bundled / name)
    found = ctypes.util.find_library("khsph")
    yield "system library path (ctypes.util.find_library)", found or "libkhsph.so.0"


def _load():
    tried = []
    for where, path in _candidates():
        if path is None:
            continue
        if "/" in path and not os.path.exists(path):
            tried.append(f"{where}: {path} (no such file)")
            continue
        try:
            return ctypes.CDLL(path), path
        except OSError as e:
            tried.append(f"{where}: {path} ({e})")
    raise ImportError("cannot load libkhsph; looked in:\n  " + "\n  ".join(tried) +
                      "\nInstall the package (pip install .), build the library in the checkout "
                      "(meson setup build && meson compile -C build), or set KHSPH_LIBRARY to "
                      "the library file.")


lib, path = _load()

c_double_p = ctypes.POINTER(ctypes.c_double)
c_int32_p = ctypes.POINTER(ctypes.c_int32)
c_size_t_p = ctypes.POINTER(ctypes.c_size_t)
f64_in = np.ctypeslib.ndpointer(np.float64, ndim=1, flags="C_CONTIGUOUS")
i32_in = np.ctypeslib.ndpointer(np.int32, ndim=1, flags="C_CONTIGUOUS")


class _SystemP(ctypes.c_void_p):
    """A khsph_system * (distinct type so handles are not mixed up)."""


class _SnapshotP(ctypes.c_void_p):
    """A khsph_snapshot *."""


def _decl(name, restype, *argtypes, errcheck=None):
    fn = getattr(lib, name)
    fn.argtypes = list(argtypes)
    fn.restype = restype
    if errcheck is not None:
        fn.errcheck = errcheck
    return fn


strerror = _decl("khsph_strerror", ctypes.c_char_p, ctypes.c_int)
errname = _decl("khsph_errname", ctypes.c_char_p, ctypes.c_int)
errmsg = _decl("khsph_errmsg", ctypes.c_char_p, _SystemP)


def raise_for(code, message=""):
    """Raise khsph.Error for a negative status code, with the library's name and text."""
    raise Error(code, errname(code).decode(), strerror(code).decode(), message)


def _check_handle(result, func, args):
    """errcheck for calls whose first argument is a system handle: a negative
    status raises; KHSPH_STOPPED (positive, not an error) passes through."""
    if result < 0:
        raise_for(result, errmsg(args[0]).decode())
    return result


def _check_plain(result, func, args):
    """errcheck for calls without a handle."""
    if result < 0:
        raise_for(result, "")
    return result


ERRBUF = 1024


def _check_errbuf(result, func, args):
    """errcheck for calls that report into a char *err buffer (second to last)."""
    if result < 0:
        buf = args[-2]
        raise_for(result, buf.value.decode() if buf is not None else "")
    return result


H, P, E = _check_handle, _check_plain, _check_errbuf
i, d, sz, u = ctypes.c_int, ctypes.c_double, ctypes.c_size_t, ctypes.c_uint
cp, vp = ctypes.c_char_p, ctypes.c_void_p
dp, szp = c_double_p, c_size_t_p

version_number = _decl("khsph_version_number", u)
version_string = _decl("khsph_version_string", cp)
has_feature = _decl("khsph_has_feature", i, cp)

create = _decl("khsph_create", i, ctypes.POINTER(_SystemP), errcheck=P)
destroy = _decl("khsph_destroy", None, _SystemP)

set_param = _decl("khsph_set", i, _SystemP, i, d, errcheck=H)
get_param = _decl("khsph_get", i, _SystemP, i, dp, errcheck=H)
set_by_name = _decl("khsph_set_by_name", i, _SystemP, cp, d, errcheck=H)
get_by_name = _decl("khsph_get_by_name", i, _SystemP, cp, dp, errcheck=H)
set_text = _decl("khsph_set_text", i, _SystemP, cp, cp, errcheck=H)
param_count = _decl("khsph_param_count", i)
param_lookup = _decl("khsph_param_lookup", i, cp, ctypes.POINTER(ctypes.c_int), errcheck=P)
param_name = _decl("khsph_param_name", cp, i)
param_units = _decl("khsph_param_units", cp, i)
param_description = _decl("khsph_param_description", cp, i)
param_info = _decl("khsph_param_info", i, i, dp, dp, dp, ctypes.POINTER(u), errcheck=P)
param_choice = _decl("khsph_param_choice", cp, i, i)
param_flag_name = _decl("khsph_param_flag_name", cp, i)
param_source = _decl("khsph_param_source", i, _SystemP, i, ctypes.POINTER(ctypes.c_int),
                     errcheck=H)
param_source_name = _decl("khsph_param_source_name", cp, i)

setup_khi = _decl("khsph_setup_khi", i, _SystemP, errcheck=H)
set_particles = _decl("khsph_set_particles", i, _SystemP, sz, f64_in, f64_in, f64_in, f64_in,
                      i32_in, vp, errcheck=H)
step = _decl("khsph_step", i, _SystemP, ctypes.c_int64, errcheck=H)
advance_to = _decl("khsph_advance_to", i, _SystemP, d, errcheck=H)
advance = _decl("khsph_advance", i, _SystemP, d, ctypes.c_int64, errcheck=H)
time_of_tstar = _decl("khsph_time_of_tstar", i, _SystemP, d, dp, errcheck=H)
stop_reason = _decl("khsph_stop_reason", i, _SystemP, ctypes.POINTER(ctypes.c_int), errcheck=H)
stop_name = _decl("khsph_stop_name", cp, i)
history_column_name = _decl("khsph_history_column_name", cp, i)
history_count = _decl("khsph_history_count", i, _SystemP, szp, errcheck=H)
history = _decl("khsph_history", i, _SystemP, i, sz, sz, f64_in, errcheck=H)

time = _decl("khsph_time", i, _SystemP, dp, errcheck=H)
tstar = _decl("khsph_tstar", i, _SystemP, dp, errcheck=H)
step_count = _decl("khsph_step_count", i, _SystemP, ctypes.POINTER(ctypes.c_int64), errcheck=H)
dt = _decl("khsph_dt", i, _SystemP, dp, errcheck=H)
particle_count = _decl("khsph_particle_count", i, _SystemP, szp, errcheck=H)
generation = _decl("khsph_generation", i, _SystemP, ctypes.POINTER(ctypes.c_uint64), errcheck=H)

field_name = _decl("khsph_field_name", cp, i)
field_lookup = _decl("khsph_field_lookup", i, cp, ctypes.POINTER(ctypes.c_int), errcheck=P)
field_is_int = _decl("khsph_field_is_int", i, i)
field_f64 = _decl("khsph_field_f64", i, _SystemP, i, ctypes.POINTER(c_double_p), errcheck=H)
field_i32 = _decl("khsph_field_i32", i, _SystemP, i, ctypes.POINTER(c_int32_p), errcheck=H)
copy_field = _decl("khsph_copy_field", i, _SystemP, i, f64_in, sz, errcheck=H)

diag_name = _decl("khsph_diag_name", cp, i)
timer_name = _decl("khsph_timer_name", cp, i)
get_timer = _decl("khsph_get_timer", i, _SystemP, i, dp, errcheck=H)
get_diag = _decl("khsph_get_diag", i, _SystemP, i, dp, errcheck=H)
amplitude_of = _decl("khsph_amplitude_of", i, sz, f64_in, i32_in, vp, d, d, d, dp, dp,
                     errcheck=P)
mixing_thickness_of = _decl("khsph_mixing_thickness_of", i, sz, f64_in, i32_in, vp, d, d, d,
                            dp, errcheck=P)
dye_amplitude_of = _decl("khsph_dye_amplitude_of", i, sz, f64_in, f64_in, vp, d, d, dp,
                         errcheck=P)
dye_mixing_thickness_of = _decl("khsph_dye_mixing_thickness_of", i, sz, f64_in, f64_in, vp, d,
                                d, d, dp, errcheck=P)

snapshot_new = _decl("khsph_snapshot_new", i, sz, ctypes.POINTER(_SnapshotP), errcheck=P)
snapshot_from_system = _decl("khsph_snapshot_from_system", i, _SystemP,
                             ctypes.POINTER(_SnapshotP), errcheck=H)
snapshot_free = _decl("khsph_snapshot_free", None, _SnapshotP)
snapshot_read = _decl("khsph_snapshot_read", i, cp, ctypes.POINTER(_SnapshotP),
                      ctypes.c_char_p, sz, errcheck=E)
snapshot_write = _decl("khsph_snapshot_write", i, _SnapshotP, cp, ctypes.c_char_p, sz,
                       errcheck=E)
snapshot_count = _decl("khsph_snapshot_count", i, _SnapshotP, szp, errcheck=P)
snapshot_get_time = _decl("khsph_snapshot_get_time", i, _SnapshotP, dp, dp,
                          ctypes.POINTER(ctypes.c_int64), errcheck=P)
snapshot_set_time = _decl("khsph_snapshot_set_time", i, _SnapshotP, d, d, ctypes.c_int64,
                          errcheck=P)
snapshot_field = _decl("khsph_snapshot_field", i, _SnapshotP, i, ctypes.POINTER(c_double_p),
                       errcheck=P)
snapshot_set_field = _decl("khsph_snapshot_set_field", i, _SnapshotP, i, f64_in, errcheck=P)
snapshot_param = _decl("khsph_snapshot_param", i, _SnapshotP, i, dp, errcheck=P)
snapshot_set_param = _decl("khsph_snapshot_set_param", i, _SnapshotP, i, d, errcheck=P)
snapshot_amplitude = _decl("khsph_snapshot_amplitude", i, _SnapshotP, dp, dp, errcheck=P)
snapshot_roughness = _decl("khsph_snapshot_roughness", i, _SnapshotP, dp, errcheck=P)
snapshot_mixing_thickness = _decl("khsph_snapshot_mixing_thickness", i, _SnapshotP, dp,
                                  errcheck=P)
snapshot_dye_measures = _decl("khsph_snapshot_dye_measures", i, _SnapshotP, dp, dp,
                              errcheck=P)
xdmf_write = _decl("khsph_xdmf_write", i, cp, sz, ctypes.POINTER(cp), dp, szp,
                   ctypes.c_char_p, sz, errcheck=E)

theory_richardson = _decl("khsph_theory_richardson", i, d, d, d, d, d, d, dp, errcheck=P)
theory_omega = _decl("khsph_theory_omega", i, d, d, d, d, d, d, d, d, d, dp, dp, errcheck=P)
theory_omega_layer = _decl("khsph_theory_omega_layer", i, d, d, d, d, d, d, d, d, d, d, dp, dp,
                           errcheck=P)
theory_growth_rate = _decl("khsph_theory_growth_rate", i, d, d, i, dp, errcheck=P)
linear_growth = _decl("khsph_linear_growth", i, _SystemP, dp, dp, errcheck=H)
fit_growth = _decl("khsph_fit_growth", i, f64_in, f64_in, sz, d, d, i, dp, dp, dp, errcheck=P)
growth_eq22 = _decl("khsph_growth_eq22", i, f64_in, f64_in, sz, d, d, dp, dp, errcheck=P)
fit_model_name = _decl("khsph_fit_model_name", cp, i)
growth_item_name = _decl("khsph_growth_item_name", cp, i)
growth_flag_name = _decl("khsph_growth_flag_name", cp, i)
# khsph_growth and khsph_growth_of return KHSPH_ERR_NODATA with every item
# written: their callers check the status themselves
growth = _decl("khsph_growth", i, _SystemP, i, f64_in, sz)
growth_of = _decl("khsph_growth_of", i, _SystemP, sz, f64_in, f64_in, vp, i, f64_in, sz)
checkpoint_write = _decl("khsph_checkpoint_write", i, _SystemP, cp, errcheck=H)
restart = _decl("khsph_restart", i, _SystemP, cp, errcheck=H)



def names(fn):
    """The names a library name function gives for 0, 1, 2, ... up to its
    first NULL: the constants of an enumeration, in value order."""
    out, k = [], 0
    while fn(k):
        out.append(fn(k).decode())
        k += 1
    return tuple(out)


def _status_codes():
    """Every status code by name (KHSPH_OK, KHSPH_STOPPED, KHSPH_ERR_*), from
    the library: the codes run without a gap from the most negative up."""
    out, code = {}, 0
    while errname(code).decode() != "KHSPH_ERR_UNKNOWN":
        out[errname(code).decode()] = code
        code -= 1
    code = 1
    while errname(code).decode() != "KHSPH_ERR_UNKNOWN":
        out[errname(code).decode()] = code
        code += 1
    return out


STATUS = _status_codes()
PARAM_FLAGS = {name: 1 << bit for bit, name in enumerate(names(param_flag_name))}
SOURCES = names(param_source_name)
FIT_MODELS = names(fit_model_name)
STOPS = names(stop_name)
HISTORY_COLUMNS = names(history_column_name)
GROWTH_ITEMS = names(growth_item_name)
GROWTH_FLAGS = {name: 1 << bit for bit, name in enumerate(names(growth_flag_name))}

_major = version_number() // 10000
if _major != SUPPORTED_MAJOR:
    raise ImportError(f"{path} is libkhsph {version_string().decode()} (major {_major}); "
                      f"this package needs major {SUPPORTED_MAJOR}")
