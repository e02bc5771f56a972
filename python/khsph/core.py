"""System, Snapshot and helpers over the C library.  Every constant (status
codes, parameter flags, choices, sources, fit models, stop rules, history
columns, growth items and flags) is read from the library at import."""

import ctypes
import math

import numpy as np

from . import _lib
from ._lib import Error

FIELDS = _lib.names(_lib.field_name)
DIAGNOSTICS = _lib.names(_lib.diag_name)
TIMERS = _lib.names(_lib.timer_name)
STATUS = _lib.STATUS
PARAM_FLAGS = _lib.PARAM_FLAGS
SOURCES = _lib.SOURCES
FIT_MODELS = _lib.FIT_MODELS
STOPS = _lib.STOPS
HISTORY_COLUMNS = _lib.HISTORY_COLUMNS
GROWTH_ITEMS = _lib.GROWTH_ITEMS
GROWTH_FLAGS = _lib.GROWTH_FLAGS


def _error(name, message):
    """A khsph.Error of the status `name` (e.g. "KHSPH_ERR_PARAM") raised by
    this package itself, with the library's text for it."""
    code = STATUS[name]
    return Error(code, name, _lib.strerror(code).decode(), message)


class StaleFieldError(RuntimeError):
    """A borrowed field view was used after the system stepped, was set up
    again or was closed: its memory now holds other data."""


def _param_index(name):
    idx = ctypes.c_int()
    try:
        _lib.param_lookup(name.encode(), ctypes.byref(idx))
    except Error as e:
        raise Error(e.code, e.name, e.text, f"unknown parameter '{name}'") from None
    return idx.value


def _field_index(name):
    idx = ctypes.c_int()
    try:
        _lib.field_lookup(name.encode(), ctypes.byref(idx))
    except Error as e:
        raise Error(e.code, e.name, e.text,
                    f"unknown field '{name}' (fields: {', '.join(FIELDS)})") from None
    return idx.value


def parameters():
    """Every library parameter: {name: dict(default, min, max, units, one
    boolean per parameter flag (structural, integer, choice, derivable,
    preset), choices, description)}.  The default is a new system's value."""
    out = {}
    for p in range(_lib.param_count()):
        dv, lo, hi, fl = ctypes.c_double(), ctypes.c_double(), ctypes.c_double(), ctypes.c_uint()
        _lib.param_info(p, ctypes.byref(dv), ctypes.byref(lo), ctypes.byref(hi), ctypes.byref(fl))
        choices = []
        while _lib.param_choice(p, len(choices)):
            choices.append(_lib.param_choice(p, len(choices)).decode())
        info = dict(default=dv.value, min=lo.value, max=hi.value,
                    units=_lib.param_units(p).decode(), choices=choices or None,
                    description=_lib.param_description(p).decode())
        info.update({flag: bool(fl.value & bit) for flag, bit in PARAM_FLAGS.items()})
        out[_lib.param_name(p).decode()] = info
    return out


_CHOICES = {name: info["choices"] for name, info in parameters().items() if info["choices"]}


class _Owner:
    """Owns the C handle; destroyed when the last System or field view that
    refers to it is gone, so a view never reads freed memory."""

    def __init__(self):
        self.ptr = _lib._SystemP()
        _lib.create(ctypes.byref(self.ptr))
        self.closed = False

    def __del__(self):
        if getattr(self, "ptr", None):
            _lib.destroy(self.ptr)
            self.ptr = None


class FieldView(np.ndarray):
    """A read-only numpy view of a library field (no copy).

    Valid until the system steps, is set up again or is closed; after that any
    use (indexing, slicing, arithmetic, numpy functions, printing, iteration,
    copy) raises StaleFieldError.  Use ``.copy()`` before stepping, or
    System.field(copy=True).  ``np.asarray(view)`` and ``view.view(np.ndarray)``
    give a plain ndarray that numpy hands out without any hook, so it escapes
    the check: it stays memory-safe (its base keeps the C handle alive, even
    after close) but shows whatever the library writes there after a step."""

    def __array_finalize__(self, obj):
        self._khsph = getattr(obj, "_khsph", None)

    def _check(self):
        src = getattr(self, "_khsph", None)
        if src is not None:
            system, gen = src
            if system._owner.closed or system.generation != gen:
                raise StaleFieldError(
                    "this field view expired when the system stepped, was set up or closed; "
                    "take a new view, or copy() before stepping")

    def _plain(self):
        self._check()
        return self.view(np.ndarray)

    def __getitem__(self, key):
        r = self._plain()[key]
        if isinstance(r, np.ndarray):  # a slice shares the memory: stays checked
            r = r.view(FieldView)
            r._khsph = self._khsph
        return r

    def __array__(self, dtype=None, copy=None):
        a = self._plain()
        return a if dtype is None else a.astype(dtype)

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        inputs = tuple(x._plain() if isinstance(x, FieldView) else x for x in inputs)
        return getattr(ufunc, method)(*inputs, **kwargs)

    def __array_function__(self, func, types, args, kwargs):
        def plain(x):
            """x with every FieldView in it as its checked plain array."""
            if isinstance(x, FieldView):
                return x._plain()
            if isinstance(x, (list, tuple)):
                return type(x)(plain(y) for y in x)
            return x
        return func(*plain(args), **{k: plain(v) for k, v in kwargs.items()})

    def __repr__(self):
        return "FieldView(" + repr(self._plain()) + ")"

    def __str__(self):
        return str(self._plain())

    def __iter__(self):
        return iter(self._plain())

    def __len__(self):
        self._check()
        return super().__len__()

    def tolist(self):
        """The values as a Python list (StaleFieldError after a step)."""
        return self._plain().tolist()

    def copy(self, order="C"):
        """A plain ndarray copy that stays valid after the next step."""
        return self._plain().copy(order=order)

    def __reduce__(self):
        return self._plain().__reduce__()


class System:
    """A particle system (khsph_system).  ``System(scheme="growth_rate", nx=80,
    density_ratio=5, ri_carrier="gravity", richardson=0.3)`` sets parameters
    by their library names; ``ri_carrier`` is applied first.  The preset
    (``scheme``: "growth_rate", the default, "shear_layer", "shear_layer_rate"
    or "paper") fills in what the caller does not set.  Use as a context
    manager or call close()."""

    def __init__(self, **params):
        self._owner = _Owner()
        items = sorted(params.items(), key=lambda kv: kv[0] != "ri_carrier")
        for name, value in items:
            self.set(name, value)

    @classmethod
    def restart(cls, path, **params):
        """A system restored from a checkpoint (parameters with their sources,
        particles, time, history, stop state); params (e.g. threads) are set
        after it.  It continues bit for bit as the run that wrote it."""
        s = cls()
        _lib.restart(s._h, str(path).encode())
        for name, value in params.items():
            s.set(name, value)
        return s

    # -- lifetime --
    def close(self):
        """Release the system.  The C handle is destroyed once no field view
        refers to it any more; views of a closed system raise StaleFieldError."""
        self._owner.closed = True
        self._owner = _CLOSED

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def _h(self):
        if self._owner.closed:
            raise _error("KHSPH_ERR_STAGE", "the system is closed")
        return self._owner.ptr

    # -- parameters --
    def set(self, name, value):
        """Set a parameter by name; a string value is a choice name or number text."""
        if isinstance(value, str):
            _lib.set_text(self._h, name.encode(), value.encode())
        else:
            _lib.set_by_name(self._h, name.encode(), float(value))

    def get(self, name):
        """A parameter's value; choice parameters give the choice name."""
        v = ctypes.c_double()
        _lib.get_param(self._h, _param_index(name), ctypes.byref(v))
        if name in _CHOICES:
            return _CHOICES[name][int(v.value)]
        return v.value

    @property
    def params(self):
        """All parameters as a dict {name: value} (effective values)."""
        return {name: self.get(name) for name in parameters()}

    def source(self, name):
        """Where a parameter's value comes from: "default", "preset", "caller"
        or "derived"."""
        v = ctypes.c_int()
        _lib.param_source(self._h, _param_index(name), ctypes.byref(v))
        return SOURCES[v.value]

    @property
    def sources(self):
        """Every parameter's source as a dict {name: source}."""
        return {name: self.source(name) for name in parameters()}

    # -- set-up and stepping --
    def setup_khi(self):
        """Lay out the paper's KHI case from the parameters."""
        _lib.setup_khi(self._h)
        return self

    def set_particles(self, x, y, vx, vy, phase, mass=None):
        """Supply particles (copied in); phase 1 (light) or 2 (heavy)."""
        arrs = [np.ascontiguousarray(a, dtype=np.float64) for a in (x, y, vx, vy)]
        ph = np.ascontiguousarray(phase, dtype=np.int32)
        n = ph.size
        if any(a.shape != (n,) for a in arrs):
            raise ValueError("x, y, vx, vy and phase must be 1-D arrays of one length")
        m = None
        if mass is not None:
            m = np.ascontiguousarray(mass, dtype=np.float64)
            if m.shape != (n,):
                raise ValueError("mass must be a 1-D array of the particle count")
        _lib.set_particles(self._h, n, *arrs, ph,
                           m.ctypes.data_as(ctypes.c_void_p) if m is not None else None)
        return self

    def _stopped(self, rc):
        return self.stop_reason if rc == STATUS["KHSPH_STOPPED"] else None

    def step(self, n=1):
        """Advance n steps.  A failure raises khsph.Error (the state stays that
        of the last good step); a stop rule that ends the call early returns
        its name ("amplitude", "roughness", "saturated"), else None."""
        return self._stopped(_lib.step(self._h, int(n)))

    def time_of(self, t_star):
        """The time t [s] of a dimensionless time t* (the library's conversion)."""
        v = ctypes.c_double()
        _lib.time_of_tstar(self._h, float(t_star), ctypes.byref(v))
        return v.value

    def advance(self, t=None, t_star=None, max_steps=None):
        """Advance to time t [s] or to dimensionless time t_star (one of
        them), landing on it; at most max_steps steps in this call when
        given.  Returns the stop rule that ended it early, or None."""
        if (t is None) == (t_star is None):
            raise TypeError("give exactly one of t and t_star")
        if t is None:
            t = self.time_of(t_star)
        steps = -1 if max_steps is None else int(max_steps)
        return self._stopped(_lib.advance(self._h, float(t), steps))

    @property
    def stop_reason(self):
        """The stop rule that has been met ("amplitude", "roughness",
        "saturated"), or None."""
        v = ctypes.c_int()
        _lib.stop_reason(self._h, ctypes.byref(v))
        return STOPS[v.value] if v.value else None

    def history(self, column=None):
        """The amplitude history the library recorded: {column: array} for
        every column (khsph.HISTORY_COLUMNS: step, t, tstar, amplitude, ...),
        or one column's array."""
        n = ctypes.c_size_t()
        _lib.history_count(self._h, ctypes.byref(n))
        cols = HISTORY_COLUMNS if column is None else (column,)
        out = {}
        for name in cols:
            if name not in HISTORY_COLUMNS:
                raise _error("KHSPH_ERR_PARAM", f"unknown history column '{name}' (columns: "
                                                f"{', '.join(HISTORY_COLUMNS)})")
            a = np.empty(n.value, dtype=np.float64)
            _lib.history(self._h, HISTORY_COLUMNS.index(name), 0, n.value, a)
            out[name] = a
        return out if column is None else out[column]

    def growth(self, model="by_seed"):
        """The library's measured growth rate of this system's history (khsph.h,
        "the measured growth rate"): a dict of every item by name (rate,
        model, tstar_from, tstar_to, amp_from, amp_to, samples, flags, theory,
        eq22, ...), the model by name, the flags as a list of names, and
        "message": why no rate could be fitted ("" when one was)."""
        v = np.empty(len(GROWTH_ITEMS), dtype=np.float64)
        rc = _lib.growth(self._h, _fit_model_index(model), v, v.size)
        return _growth_result(self, rc, v)

    def growth_of(self, t_star, amplitude, roughness=None, model="by_seed"):
        """The same measurement for an amplitude history from elsewhere, with
        this system's parameters as its settings (no particles needed)."""
        t = np.ascontiguousarray(t_star, dtype=np.float64)
        a = np.ascontiguousarray(amplitude, dtype=np.float64)
        r = None if roughness is None else np.ascontiguousarray(roughness, dtype=np.float64)
        if a.shape != t.shape or (r is not None and r.shape != t.shape):
            raise ValueError("t_star, amplitude and roughness must have one length")
        v = np.empty(len(GROWTH_ITEMS), dtype=np.float64)
        rc = _lib.growth_of(self._h, t.size, t, a,
                            None if r is None else r.ctypes.data_as(ctypes.c_void_p),
                            _fit_model_index(model), v, v.size)
        return _growth_result(self, rc, v)

    def checkpoint(self, path):
        """Write a checkpoint (HDF5, atomically) that System.restart continues
        bit for bit."""
        _lib.checkpoint_write(self._h, str(path).encode())

    # -- queries --
    def _double(self, fn):
        v = ctypes.c_double()
        fn(self._h, ctypes.byref(v))
        return v.value

    time = property(lambda self: self._double(_lib.time), doc="time t [s]")
    t_star = property(lambda self: self._double(_lib.tstar), doc="t* = t |U1-U2| / H")
    dt = property(lambda self: self._double(_lib.dt), doc="the next time step [s]")

    @property
    def step_count(self):
        """Steps taken since set-up."""
        v = ctypes.c_int64()
        _lib.step_count(self._h, ctypes.byref(v))
        return v.value

    @property
    def particle_count(self):
        """Number of particles."""
        v = ctypes.c_size_t()
        _lib.particle_count(self._h, ctypes.byref(v))
        return v.value

    @property
    def generation(self):
        """Incremented by every call that moves or replaces particle data."""
        v = ctypes.c_uint64()
        _lib.generation(self._h, ctypes.byref(v))
        return v.value

    def field(self, name, copy=False):
        """A field (x, y, vx, vy, density, pressure, mass, phase, id) in the
        library's cell order.  copy=False: a read-only FieldView sharing the
        library's memory, valid until the next step; copy=True: a new array."""
        f = _field_index(name)
        n = self.particle_count
        if copy:
            out = np.empty(n, dtype=np.float64)
            _lib.copy_field(self._h, f, out, n)
            return out.astype(np.int32) if _lib.field_is_int(f) else out
        is_int = _lib.field_is_int(f)
        p = _lib.c_int32_p() if is_int else _lib.c_double_p()
        (_lib.field_i32 if is_int else _lib.field_f64)(self._h, f, ctypes.byref(p))
        ctype = ctypes.c_int32 if is_int else ctypes.c_double
        buf = (ctype * n).from_address(ctypes.addressof(p.contents))
        buf._owner = self._owner  # every view's base chain keeps the C memory alive
        view = np.ctypeslib.as_array(buf).view(FieldView)
        view.flags.writeable = False
        view._khsph = (self, self.generation)
        return view

    def diag(self, name):
        """A diagnostic by name (khsph.DIAGNOSTICS): amplitude, amplitude_halfheight,
        kinetic_energy, potential_energy, momentum_x, momentum_y, density_deviation, mass,
        pairs, max_neighbours, wall_reflections, roughness, mixing_thickness,
        vertical_kinetic_energy, and with dye = 1 dye_amplitude and dye_mixing_thickness."""
        if name not in DIAGNOSTICS:
            raise _error("KHSPH_ERR_PARAM",
                         f"unknown diagnostic '{name}' (diagnostics: {', '.join(DIAGNOSTICS)})")
        v = ctypes.c_double()
        _lib.get_diag(self._h, DIAGNOSTICS.index(name), ctypes.byref(v))
        return v.value

    def diagnostics(self):
        """Every diagnostic as a dict {name: value}; the dye's only with dye = 1."""
        dye = self.get("dye") > 0
        return {name: self.diag(name) for name in DIAGNOSTICS
                if dye or not name.startswith("dye_")}

    def timers(self):
        """Seconds per pass accumulated while the profile parameter is 1."""
        out = {}
        for k, name in enumerate(TIMERS):
            v = ctypes.c_double()
            _lib.get_timer(self._h, k, ctypes.byref(v))
            out[name] = v.value
        return out

    def linear_growth(self, walls=True):
        """Linear theory G_e for this system (with walls at H/2, or unbounded)."""
        gi, gw = ctypes.c_double(), ctypes.c_double()
        _lib.linear_growth(self._h, ctypes.byref(gi), ctypes.byref(gw))
        return gw.value if walls else gi.value

    def snapshot(self):
        """A Snapshot (copy) of the current state."""
        p = _lib._SnapshotP()
        _lib.snapshot_from_system(self._h, ctypes.byref(p))
        return Snapshot(p)


class _Closed:
    """The owner of a closed System."""

    closed = True
    ptr = None


_CLOSED = _Closed()


class Snapshot:
    """A snapshot: fields, time and parameters of one instant; read and
    written as HDF5 by the library (atomic writes)."""

    def __init__(self, ptr):
        self._p = ptr

    def __del__(self):
        if getattr(self, "_p", None):
            _lib.snapshot_free(self._p)
            self._p = None

    @classmethod
    def read(cls, path):
        """Read a snapshot (or checkpoint) file; khsph.Error says what is wrong with a bad one."""
        p = _lib._SnapshotP()
        err = ctypes.create_string_buffer(_lib.ERRBUF)
        _lib.snapshot_read(str(path).encode(), ctypes.byref(p), err, _lib.ERRBUF)
        return cls(p)

    @classmethod
    def from_arrays(cls, t_star=0.0, t=None, params=None, **fields):
        """A snapshot built from arrays (x, y and phase required)."""
        n = len(fields["x"])
        p = _lib._SnapshotP()
        _lib.snapshot_new(n, ctypes.byref(p))
        s = cls(p)
        for name, values in fields.items():
            _lib.snapshot_set_field(p, _field_index(name),
                                    np.ascontiguousarray(values, dtype=np.float64))
        _lib.snapshot_set_time(p, float(t if t is not None else t_star), float(t_star), 0)
        for name, v in (params or {}).items():
            _lib.snapshot_set_param(p, _param_index(name), float(v))
        return s

    def write(self, path):
        """Write the snapshot as a sealed HDF5 file, atomically (docs/reference.md)."""
        err = ctypes.create_string_buffer(_lib.ERRBUF)
        _lib.snapshot_write(self._p, str(path).encode(), err, _lib.ERRBUF)

    def __len__(self):
        v = ctypes.c_size_t()
        _lib.snapshot_count(self._p, ctypes.byref(v))
        return v.value

    def _times(self):
        t, ts, st = ctypes.c_double(), ctypes.c_double(), ctypes.c_int64()
        _lib.snapshot_get_time(self._p, ctypes.byref(t), ctypes.byref(ts), ctypes.byref(st))
        return t.value, ts.value, st.value

    time = property(lambda self: self._times()[0], doc="time t [s]")
    t_star = property(lambda self: self._times()[1], doc="t* = t |U1-U2| / H")
    step = property(lambda self: self._times()[2], doc="step count")

    @property
    def fields(self):
        """Names of the fields present."""
        out = []
        for name in FIELDS:
            try:
                self.field(name)
                out.append(name)
            except Error:
                pass
        return out

    def field(self, name):
        """A copy of a field (phase and id as int32)."""
        f = _field_index(name)
        p = _lib.c_double_p()
        _lib.snapshot_field(self._p, f, ctypes.byref(p))
        a = np.ctypeslib.as_array(p, shape=(len(self),)).copy()
        return a.astype(np.int32) if _lib.field_is_int(f) else a

    @property
    def params(self):
        """The case parameters the snapshot recorded, {name: value} (choices as numbers)."""
        out = {}
        for name in parameters():
            v = ctypes.c_double()
            try:
                _lib.snapshot_param(self._p, _param_index(name), ctypes.byref(v))
                out[name] = v.value
            except Error:
                pass
        return out

    def amplitude(self):
        """(zeta, halfheight) of the interface."""
        z, h = ctypes.c_double(), ctypes.c_double()
        _lib.snapshot_amplitude(self._p, ctypes.byref(z), ctypes.byref(h))
        return z.value, h.value

    def roughness(self):
        """The interface's grid-scale roughness [m] (diagnostic 'roughness')."""
        r = ctypes.c_double()
        _lib.snapshot_roughness(self._p, ctypes.byref(r))
        return r.value

    def mixing_thickness(self):
        """The mixing-layer thickness [m] (diagnostic 'mixing_thickness'; bands dx high)."""
        r = ctypes.c_double()
        _lib.snapshot_mixing_thickness(self._p, ctypes.byref(r))
        return r.value

    def dye_measures(self):
        """The dye's amplitude and mixing thickness [m] (diagnostics 'dye_amplitude' and
        'dye_mixing_thickness'); a snapshot without the dye field raises."""
        z, m = ctypes.c_double(), ctypes.c_double()
        _lib.snapshot_dye_measures(self._p, ctypes.byref(z), ctypes.byref(m))
        return z.value, m.value


# ---- theory and measurement ----
def growth_rate(density_ratio, richardson, walls=True):
    """Linear theory G = Im(w) H / |U1-U2| for L = H (eq. 20; walls at H/2)."""
    g = ctypes.c_double()
    _lib.theory_growth_rate(float(density_ratio), float(richardson), int(bool(walls)),
                            ctypes.byref(g))
    return g.value


def omega(rho1, rho2, u1, u2, g=0.0, sigma=0.0, k=2 * math.pi, h1=math.inf, h2=math.inf,
          thickness=0.0):
    """Complex frequency [1/s] of the unstable KH mode: rho1 at u1 above the
    interface, rho2 at u2 below, walls at h1 above and h2 below (inf: none).
    thickness = 0: the vortex sheet; > 0: U = (u1+u2)/2 + (u1-u2)/2
    tanh(y/thickness), the Taylor-Goldstein problem (khsph_theory_omega_layer).
    The imaginary part is the growth rate; a stable case gives 0 (and, for a
    layer, a NaN real part)."""
    re, im = ctypes.c_double(), ctypes.c_double()
    _lib.theory_omega_layer(float(rho1), float(rho2), float(u1), float(u2), float(g),
                            float(sigma), float(k), float(h1), float(h2), float(thickness),
                            ctypes.byref(re), ctypes.byref(im))
    return complex(re.value, im.value)


def richardson(rho1, rho2, du, g, sigma, k=2 * math.pi):
    """Ri of eq. 21."""
    r = ctypes.c_double()
    _lib.theory_richardson(rho1, rho2, du, g, sigma, k, ctypes.byref(r))
    return r.value


def _fit_model_index(model):
    if model not in FIT_MODELS:
        raise _error("KHSPH_ERR_RANGE",
                     f"unknown fit model '{model}' (models: {', '.join(FIT_MODELS)})")
    return FIT_MODELS.index(model)


def _growth_result(system, rc, v):
    """khsph_growth's items as a dict; KHSPH_ERR_NODATA is a result (no rate),
    any other failure raises."""
    if rc < 0 and rc != STATUS["KHSPH_ERR_NODATA"]:
        _lib.raise_for(rc, _lib.errmsg(system._h).decode())
    out = dict(zip(GROWTH_ITEMS, v.tolist()))
    out["model"] = FIT_MODELS[int(out["model"])]
    bits = int(out["flags"])
    out["flags"] = [name for name, bit in GROWTH_FLAGS.items() if bits & bit]
    out["message"] = _lib.errmsg(system._h).decode() if rc < 0 else ""
    return out


def _particle_arrays(pos, values, dtype, volume):
    """Positions, one per-particle quantity and optional volumes as contiguous arrays of one
    length, and the volumes as the C function's pointer (None: every particle alike)."""
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    values = np.ascontiguousarray(values, dtype=dtype)
    if values.shape != pos.shape:
        raise ValueError("the positions and the per-particle values must have one length")
    if volume is None:
        return pos, values, None, None
    v = np.ascontiguousarray(volume, dtype=np.float64)
    if v.shape != pos.shape:
        raise ValueError("volume must have the length of the positions")
    return pos, values, v, v.ctypes.data_as(ctypes.c_void_p)


def mixing_thickness(y, phase, length=1.0, height=1.0, band=0.0, volume=None):
    """The mixing-layer thickness of any particle data (khsph_mixing_thickness_of): the sum
    over bands `band` high of 4 f (1 - f) band, f the heavy (phase 2) volume fraction; volume
    None: all length * height / n; band <= 0: sqrt(length * height / n)."""
    y, ph, v, vp = _particle_arrays(y, phase, np.int32, volume)
    out = ctypes.c_double()
    _lib.mixing_thickness_of(y.size, y, ph, vp, float(length), float(height), float(band),
                             ctypes.byref(out))
    return out.value


def dye_amplitude(x, dye, length=1.0, height=1.0, volume=None):
    """The dye's first Fourier mode of any particle data (khsph_dye_amplitude_of):
    (2/L) |sum V C e^{-i k x}|, k = 2 pi / length; volume None: all length * height / n."""
    x, c, v, vp = _particle_arrays(x, dye, np.float64, volume)
    out = ctypes.c_double()
    _lib.dye_amplitude_of(x.size, x, c, vp, float(length), float(height), ctypes.byref(out))
    return out.value


def dye_mixing_thickness(y, dye, length=1.0, height=1.0, band=0.0, volume=None):
    """The mixing thickness with the bands' mean dye for f (khsph_dye_mixing_thickness_of);
    volume None: all length * height / n; band <= 0: sqrt(length * height / n)."""
    y, c, v, vp = _particle_arrays(y, dye, np.float64, volume)
    out = ctypes.c_double()
    _lib.dye_mixing_thickness_of(y.size, y, c, vp, float(length), float(height), float(band),
                                 ctypes.byref(out))
    return out.value


def fit_growth(t_star, amplitude, lo, hi, model="cosh"):
    """Fitted growth rate over amplitudes in [lo, hi]: model 'cosh'
    (a e^{Gt} + b e^{-Gt}), 'exp', or 'sinh' (a sinh(G t) from t = 0, the flow seed's
    response; signed: G < 0 is a sin(-G t)).  Returns (G, t_from, t_to)."""
    t = np.ascontiguousarray(t_star, dtype=np.float64)
    a = np.ascontiguousarray(amplitude, dtype=np.float64)
    g, t0, t1 = ctypes.c_double(), ctypes.c_double(), ctypes.c_double()
    _lib.fit_growth(t, a, t.size, lo, hi, _fit_model_index(model), ctypes.byref(g),
                    ctypes.byref(t0), ctypes.byref(t1))
    return g.value, t0.value, t1.value


def growth_eq22(t_star, amplitude, zeta0, level):
    """The paper's eq. 22 secant at the given amplitude level: (G_n, t*)."""
    t = np.ascontiguousarray(t_star, dtype=np.float64)
    a = np.ascontiguousarray(amplitude, dtype=np.float64)
    g, ta = ctypes.c_double(), ctypes.c_double()
    _lib.growth_eq22(t, a, t.size, zeta0, level, ctypes.byref(g), ctypes.byref(ta))
    return g.value, ta.value
