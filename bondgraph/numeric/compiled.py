"""The ``"compiled"`` backend: generated C, built at run time with the system
compiler (``cc -O2 -shared -fPIC``) and loaded with :mod:`ctypes`.

ctypes is in the standard library, so this backend adds no dependency; the
only requirement is a C compiler (``$BONDGRAPH_CC``, ``$CC``, else ``cc``,
``gcc`` or ``clang`` on the PATH). Without one, :func:`compiled_model` warns
once with :class:`CompilerWarning` and returns the numpy model.

It is built from two translation units: the integration loops, the same for
every model (they read its sizes from constants its unit defines), and the
model's code. The loops' object is compiled once per compiler and flags and
kept (in the process, and signed in the model cache), so that a model's
cold build compiles only its own code; when it must be compiled, it is in a
process of its own while the model's code is generated.

The library holds the right-hand side, its analytic Jacobian (see
:mod:`bondgraph.numeric.ccode`), the C integration loop
(:mod:`bondgraph.numeric.integrators`) and its batched form for parameter
studies (:mod:`bondgraph.numeric.batch`). It is cached on disk
(:mod:`bondgraph.cache.store`), keyed on the model's structure, the options,
the library version, the generator's own source and the compiler and flags.

Outputs and energy along a trajectory: the velocities come from the compiled
``bg_velocities`` and only the vectorised output expressions are generated in
Python (no numpy model of the right-hand side is built); models with algebraic
unknowns, and the mass matrix, use the numpy model, built lazily on first use.
"""

import ctypes
import hashlib
import tempfile
import time
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..exceptions import BondGraphError, CacheError, ParameterError, SimulationError
from ..cache import store as _cache
from ..cache.library import open_library
from . import options as _opts
from .implicit import BDF_DEFAULTS, IMPLICIT_METHODS
from .integrators import (C_METHODS, STATUS_MESSAGES, CSolution, loops_glue, loops_header,
                          loops_source)
from .model import NumericModel, with_input_derivatives
from .static_c import c_files_digest
from .toolchain import (DEFAULT_CFLAGS, CompilerWarning, _compiler_id, compile_shared,
                        find_compiler)

__all__ = ["CompiledModel", "compiled_model", "find_compiler", "CompilerWarning",
           "DEFAULT_CFLAGS", "compile_shared"]

def _generator_version():
    # The cache must be invalidated when the generator changes, even if the
    # library's version number does not (development builds).
    # The static C (csrc/*.c, *.h) is part of it: the key is made before any
    # source is generated.
    here = Path(__file__).parent
    h = hashlib.sha256()
    for name in ("ccode.py", "cblock.py", "cmass.py", "chistory.py", "integrators.py",
                 "implicit.py", "codegen.py", "batch.py", "history.py", "switching.py",
                 "stages.py", "static_c.py"):
        h.update((here / name).read_bytes())
    h.update(c_files_digest().encode())
    return h.hexdigest()[:16]


def build_library(eqs, cflags=DEFAULT_CFLAGS, use_cache=True, cache_root=None,
                  jacobian="auto", structure_key=None, mass_solve="auto"):
    """Generate, compile (or fetch from the cache) the library of ``eqs``.

    ``structure_key`` (optional) stands in for
    :func:`~bondgraph.cache.store.equations_key` in the cache key: a string
    that identifies the equations as well (e.g. the key under which they were
    themselves cached, :func:`~bondgraph.cache.store.cached_model`). Hashing
    the srepr of big equations costs seconds (2.4 s for the 18-DOF drill
    string), which a warm start must not pay.

    Returns
    -------
    SimpleNamespace
        ``path`` (the cached library, None if uncached), ``source`` (C),
        ``from_cache`` (bool), ``key``, ``build_time`` (seconds spent
        generating and compiling; 0 if cached), and ``image`` and
        ``identity``: the library's bytes (as checked, if from the cache) and
        their tag, which :class:`CompiledModel` opens
        (:func:`bondgraph.cache.library.open_library`: never the cache file).
    """
    from ..version import __version__
    cc = find_compiler()
    if cc is None:
        raise BondGraphError("no C compiler found")
    structure = (_cache.equations_key(eqs) if structure_key is None
                 else ("given", str(structure_key)))
    key = _cache.digest("compiled", structure, __version__,
                        _generator_version(), _compiler_id(cc), tuple(cflags),
                        {"jacobian": jacobian, "mass_solve": mass_solve})
    if use_cache:
        hit = _cache.load_library_entry(key, cache_root)
        if hit is None:
            # One process compiles a library; another that wants it waits and
            # loads it (_cache.building).
            with _cache.building(key, cache_root, "compiled"):
                hit = _cache.load_library_entry(key, cache_root)
                if hit is None:
                    return _build_library(eqs, cflags, use_cache, cache_root, jacobian,
                                          mass_solve, cc, key)
        path, source, meta, image = hit
        return SimpleNamespace(path=path, source=source, from_cache=True, key=key,
                               build_time=0.0, use_cache=True, cache_root=cache_root,
                               image=image, identity=meta["library_hmac"])
    return _build_library(eqs, cflags, use_cache, cache_root, jacobian, mass_solve, cc, key)


def _build_library(eqs, cflags, use_cache, cache_root, jacobian, mass_solve, cc, key):
    from ..version import __version__
    from ..build_stages import stage
    from .ccode import c_source            # SymPy: only when a library is generated
    start = time.perf_counter()
    loops, loops_key, loops_object = _loops_object(cc, cflags, use_cache, cache_root)
    generated = []

    def model_source():
        stage("code generation")
        generated.append(c_source(eqs, prefix="bg", jacobian=jacobian, mass_solve=mass_solve)
                         + loops_glue(eqs, jacobian=jacobian not in (False, None)))
        stage("compilation")
        return generated[0]

    def keep(obj):
        _LOOPS_OBJECTS[loops_key] = obj
        if use_cache:
            _cache.store_entry(loops_key, obj, cache_root, folder="objects")

    with tempfile.TemporaryDirectory(prefix="bondgraph-build-") as tmp:
        built = compile_shared(model_source, Path(tmp) / "model.so", cc, cflags,
                               loops=loops, loops_object=loops_object, keep_loops_object=keep)
        # The library as one translation unit (what `sources` shows, and what
        # compiles alone): the model's code, then the loops.
        source = generated[0] + loops
        elapsed = time.perf_counter() - start
        image = Path(built).read_bytes()
        if use_cache:
            try:
                path = _cache.store_library_entry(
                    key, source, built, {"model": eqs.name, "version": __version__,
                                         "compiler": _compiler_id(cc),
                                         "cflags": list(cflags)}, cache_root)
                return SimpleNamespace(path=path, source=source, from_cache=False,
                                       key=key, build_time=elapsed, use_cache=True,
                                       cache_root=cache_root, image=image,
                                       identity=_cache.library_tag(image, key))
            except (OSError, CacheError) as exc:
                _cache.warn_once(f"cannot write the model cache ({exc}); set "
                                 f"BONDGRAPH_CACHE_DIR to a writable directory")
    # Uncached: only in memory, opened from a private copy like a cached one.
    return SimpleNamespace(path=None, source=source, from_cache=False, key=key,
                           build_time=elapsed, temporary=True, image=image,
                           identity=hashlib.sha256(image).hexdigest())


#: The loops' compiled object per (source digest, compiler, flags), for the
#: builds of this process.
_LOOPS_OBJECTS = {}


def _loops_object(cc, cflags, use_cache, cache_root):
    """The loops' C, its key, and its compiled object if one is at hand (this
    process's, else the model cache's: read only if its tag verifies)."""
    text = loops_header() + loops_source()
    key = ("loops", hashlib.sha256(text.encode()).hexdigest(), _compiler_id(cc),
           tuple(cflags))
    obj = _LOOPS_OBJECTS.get(key)
    if obj is None and use_cache:
        hit, value = _cache.load_entry(key, cache_root, folder="objects")
        if hit and isinstance(value, bytes):
            obj = _LOOPS_OBJECTS[key] = value
    return text, key, obj


_dbl, _vp = ctypes.c_double, ctypes.c_void_p

#: The C loops and the options each takes beyond max_step and first_step.
_LOOPS = tuple(C_METHODS) + tuple(IMPLICIT_METHODS)
_LOOP_OPTIONS = {m: () for m in C_METHODS}
_LOOP_OPTIONS["BDF"] = tuple(BDF_DEFAULTS)


_MORE_STATUS = {-5: "Out of memory for the integrator's work arrays."}


def _bdf_options(options):
    o = {**BDF_DEFAULTS, **options}
    age, tol = o["jac_max_age"], o["lu_tolerance"]
    if not (isinstance(age, (int, np.integer)) and age >= 0):
        raise ParameterError(f"jac_max_age = {age!r}; expected a whole number of steps >= 0 "
                             f"(0: refresh the Jacobian only when Newton fails)")
    if not (isinstance(tol, (int, float)) and 0 <= tol < 1):
        raise ParameterError(f"lu_tolerance = {tol!r}; expected a number in [0, 1) (0: "
                             f"refactor whenever h/alpha changes)")
    return np.array([float(age), float(tol)])


def _ptr(a):
    return a.ctypes.data


class CompiledModel(NumericModel):
    """A :class:`NumericModel` whose ``rhs`` and ``jacobian`` run compiled C,
    with a C integration loop (:meth:`integrate`).

    Same calling convention: ``rhs(t, x, u, p)`` and ``jacobian(t, x, u, p)``
    (``d(dx/dt)/dx``, shape (n, n)). Inputs may also be given as
    piecewise-linear tables ``(t_k, u_k)``, in both the Python and the C loop.
    """

    def __init__(self, eqs, build):
        # Not NumericModel.__init__: the Python sources are built lazily, only
        # if outputs are evaluated (they are the costly part for big models).
        # What runs the C code reads the signature, not the equations, so that
        # a LazyEquations (a warm start from the cache) stays unloaded.
        self.equations = eqs
        self.backend = "compiled"
        self.signature = es = eqs.signature
        self.state_names = es.state_names
        self.input_names = es.input_names
        self.parameter_names = es.parameter_names
        self.build = build
        self._numpy = None
        # From a private copy of the checked bytes, never from the cache file,
        # which dlopen would map: truncated later, it would kill this process.
        folder = None if build.path is None else Path(build.path).parent
        image = getattr(build, "image", None)
        if image is None:               # a build made elsewhere: its file, as given
            image = Path(build.path).read_bytes()
            build.image, build.identity = image, hashlib.sha256(image).hexdigest()
        self._lib = lib = open_library(image, build.identity, folder)
        sig = [_dbl, _vp, _vp, _vp, _vp, _vp]
        for name in ("bg_rhs", "bg_jacobian"):
            fn = getattr(lib, name)
            fn.argtypes, fn.restype = sig, ctypes.c_int
        lib.bg_integrate_rk45.argtypes = [_dbl, _dbl, _vp, _vp, _vp, _vp, _vp, _vp, _dbl,
                                          _vp, _dbl, _dbl, ctypes.c_long, _vp,
                                          ctypes.POINTER(CSolution)]
        lib.bg_integrate_rk45.restype = ctypes.c_int
        lib.bg_integrate_bdf.argtypes = (lib.bg_integrate_rk45.argtypes[:-1] +
                                         [_vp, ctypes.POINTER(CSolution)])
        lib.bg_integrate_bdf.restype = ctypes.c_int
        lib.bg_free_solution.argtypes = [ctypes.POINTER(CSolution)]
        lib.bg_free_solution.restype = None
        self._c_rhs, self._c_jac = lib.bg_rhs, lib.bg_jacobian
        try:
            self._c_vel = lib.bg_velocities
            self._c_vel.argtypes, self._c_vel.restype = sig, ctypes.c_int
        except AttributeError:          # no velocities (or an older library)
            self._c_vel = None
        ns, nd = len(es.switching), es.n_delays
        if ns or nd:
            lib.bg_internals.argtypes, lib.bg_internals.restype = \
                [_dbl, _vp, _vp, _vp, _vp, _vp, _vp], ctypes.c_int
            lib.bg_internals_many.argtypes = [ctypes.c_long] + [_vp] * 7
            lib.bg_internals_many.restype = ctypes.c_int
        if nd:
            hsig = [_dbl, _vp, _vp, _vp]
            for name in ("bg_history_reset", "bg_history_overran"):
                fn = getattr(lib, name)
                fn.argtypes, fn.restype = hsig, ctypes.c_int
            lib.bg_history_push.argtypes = hsig + [_vp]
            lib.bg_history_push.restype = ctypes.c_int
        self._s_buf, self._h_buf = np.zeros(max(ns, 1)), np.zeros(max(nd, 1))
        self._output_fns = {}
        self._n = len(es.state_names)
        # Newton warm start of the algebraic unknowns, shared by all calls.
        self._z = np.zeros(max(1, es.n_algebraic))
        self._zp = _ptr(self._z)

    @property
    def sources(self):
        """The generated C source."""
        return {"c": self.build.source}

    @property
    def numpy_model(self):
        """The numpy model of the same equations (for outputs along trajectories)."""
        if self._numpy is None:
            self._numpy = NumericModel(self.equations)
        return self._numpy

    # -- calls ----------------------------------------------------------------
    def _check(self, rc, t):
        if rc == 1:
            raise SimulationError("the mass matrix is not positive definite at this state "
                                  "(the model left its physical range?)")
        sig = self.signature
        if rc == 2:
            raise SimulationError(
                f"'{sig.name}': Newton on {sig.algebraic_text} did not converge, or found "
                f"no real solution, at t = {t:g}", t=t)
        if rc == 3:
            raise SimulationError(
                f"'{sig.name}': the stick-slip efforts of {list(sig.switching)} are not "
                f"determined at t={t} (their flows do not respond to them independently)")
        raise SimulationError(f"'{sig.name}': the compiled right-hand side "
                              f"returned error code {rc} at t={t}")

    def rhs(self, t, x, u, p):
        """dx/dt at one state (compiled)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        u = np.ascontiguousarray(u, dtype=np.float64)
        p = np.ascontiguousarray(p, dtype=np.float64)
        dx = np.empty(self._n)
        rc = self._c_rhs(t, _ptr(x), _ptr(u), _ptr(p), self._zp, _ptr(dx))
        if rc:
            self._check(rc, t)
        return dx

    def jacobian(self, t, x, u, p):
        """``d(dx/dt)/dx`` at one state, shape (n, n) (analytic; see ccode)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        u = np.ascontiguousarray(u, dtype=np.float64)
        p = np.ascontiguousarray(p, dtype=np.float64)
        J = np.empty((self._n, self._n))
        rc = self._c_jac(t, _ptr(x), _ptr(u), _ptr(p), self._zp, _ptr(J))
        if rc:
            self._check(rc, t)
        return J

    def ode_function(self, u_of_t, p, jac=False):
        """``fun(t, x)`` (or the Jacobian) for :func:`solve_ivp`, with the
        parameter and constant-input pointers bound once (saves ~1 µs a call)."""
        p = np.ascontiguousarray(p, dtype=np.float64)
        pp, zp, n, c = _ptr(p), self._zp, self._n, (self._c_jac if jac else self._c_rhs)
        shape = (n, n) if jac else (n,)
        check = self._check
        const = getattr(u_of_t, "constant", None)
        if const is not None or not self.input_names:
            ubuf = np.ascontiguousarray(const if const is not None else np.zeros(1),
                                        dtype=np.float64)
            up = _ptr(ubuf)

            def fun(t, x):
                x = np.ascontiguousarray(x, dtype=np.float64)
                out = np.empty(shape)
                rc = c(t, x.ctypes.data, up, pp, zp, out.ctypes.data)
                if rc:
                    check(rc, t)
                return out
        else:
            def fun(t, x):
                x = np.ascontiguousarray(x, dtype=np.float64)
                u = np.ascontiguousarray(u_of_t(t), dtype=np.float64)
                out = np.empty(shape)
                rc = c(t, x.ctypes.data, u.ctypes.data, pp, zp, out.ctypes.data)
                if rc:
                    check(rc, t)
                return out
        fun.p_ref = p       # keep the parameter buffer alive with the closure
        return fun

    # -- inputs ----------------------------------------------------------------
    def _normalise_inputs(self, inputs):
        inputs = with_input_derivatives(self.signature, inputs)
        out = {}
        for k, v in inputs.items():
            if isinstance(v, tuple) and len(v) == 2 and not callable(v):
                tt = np.asarray(v[0], dtype=float).reshape(-1)
                uu = np.asarray(v[1], dtype=float).reshape(-1)
                if tt.size == 0 or tt.shape != uu.shape or np.any(np.diff(tt) < 0):
                    raise ParameterError(
                        f"'{self.signature.name}': input '{k}' table has {tt.size} times "
                        f"and {uu.size} values; expected two equal-length sequences with "
                        f"non-decreasing times")
                out[k] = (tt, uu)
            else:
                out[k] = v
        return out

    def input_function(self, inputs=None):
        """``u(t)`` from numbers, functions of time, or tables ``(t_k, u_k)``
        (piecewise linear, constant outside; :func:`numpy.interp`)."""
        norm = self._normalise_inputs(inputs)
        plain = {k: ((lambda tt, uu: (lambda t: float(np.interp(t, tt, uu))))(*v)
                     if isinstance(v, tuple) else v) for k, v in norm.items()}
        u = NumericModel.input_function(self, plain)
        if all(not callable(v) and not isinstance(v, tuple) for v in norm.values()):
            u.constant = u(0.0)
        return u

    def input_tables(self, inputs=None):
        """``(counts, times, values)`` arrays for the C loop, or None if an input
        is a Python callable (which the C loop cannot call)."""
        norm = self._normalise_inputs(inputs)
        self.input_function(inputs)            # the same checks of names
        counts, ts, vs = [], [], []
        for name in self.input_names:
            v = norm[name]
            if isinstance(v, tuple):
                tt, uu = v
            elif callable(v):
                return None
            else:
                tt, uu = np.zeros(1), np.array([float(v)])
            counts.append(tt.size)
            ts.append(tt)
            vs.append(uu)
        if not counts:
            return np.zeros(1, dtype=np.int_), np.zeros(1), np.zeros(1)
        return (np.array(counts, dtype=np.int_), np.ascontiguousarray(np.concatenate(ts)),
                np.ascontiguousarray(np.concatenate(vs)))

    def c_integration_possible(self, method, inputs, options):
        """``(True, "")`` if :meth:`integrate` can run this case, else
        ``(False, reason)``."""
        if method not in _LOOPS:
            return False, f"method {method!r} has no C loop (C loops: {list(_LOOPS)})"
        extra = set(options) - {"max_step", "first_step"} - set(_LOOP_OPTIONS[method])
        if extra:
            return False, f"options {sorted(extra)} are only supported by solve_ivp"
        if not self._n:
            return False, "the model has no states"
        if method in IMPLICIT_METHODS and self.signature.n_delays:
            return False, (f"the C {method} loop records no history for the model's delays; "
                           f"use RK45 or solve_ivp")
        if self.input_tables(inputs) is None:
            return False, ("an input is a Python function; give inputs as numbers or "
                           "tables (t, u) for the C loop")
        return True, ""

    # -- the C loop --------------------------------------------------------------
    def integrate(self, t_span, y0, p, inputs=None, method="RK45", t_eval=None,
                  rtol=1e-3, atol=1e-6, max_step=np.inf, first_step=None, **options):
        """Integrate in C; returns an object like :func:`solve_ivp`'s result
        (``t``, ``y``, ``nfev``, ``njev``, ``nlu``, ``status``, ``message``,
        ``success``) plus ``nsteps`` and ``nrejected``.

        Same semantics as ``solve_ivp(method=...)`` for ``rtol``, ``atol``
        (scalar or per state), ``max_step``, ``first_step`` and ``t_eval``.
        ``method="RK45"`` takes scipy's steps; ``"BDF"`` is scipy's BDF with the
        generated Jacobian, and takes the options ``jac_max_age`` and
        ``lu_tolerance`` (:mod:`bondgraph.numeric.implicit`; both 0: scipy's steps).
        """
        if method not in _LOOPS:
            raise ParameterError(f"method {method!r} has no C loop; expected one of "
                                 f"{list(_LOOPS)}")
        if method in IMPLICIT_METHODS and self.signature.n_delays:
            raise ParameterError(f"the C {method} loop records no history for the delays of "
                                 f"'{self.signature.name}'; use method='RK45' or solve_ivp")
        unknown = set(options) - set(_LOOP_OPTIONS[method])
        if unknown:
            raise ParameterError(f"options {sorted(unknown)} are not options of the C "
                                 f"{method} loop; it takes max_step, first_step"
                                 + "".join(f", {k}" for k in _LOOP_OPTIONS[method]))
        t0, t1 = _opts.validate_t_span(t_span)
        n = self._n
        y0 = np.ascontiguousarray(y0, dtype=np.float64).reshape(-1)
        if y0.shape != (n,):
            raise ParameterError(f"y0 has {y0.size} entries; expected {n}")
        p = np.ascontiguousarray(p, dtype=np.float64)
        rtol, atol_v = _opts.validate_tol(rtol, atol, n)
        max_step = _opts.validate_max_step(max_step)
        fs = _opts.validate_first_step(first_step, t0, t1)
        fs = 0.0 if fs is None else fs
        te = _opts.validate_t_eval(t_eval, t0, t1)
        if te is not None:
            n_eval = te.size
        else:
            te, n_eval = np.zeros(1), 0
        tables = self.input_tables(inputs)
        if tables is None:
            raise ParameterError("the C loop needs inputs as numbers or tables (t, u); "
                                 "an input is a Python function")
        counts, ut, uv = tables
        counts = np.ascontiguousarray(counts, dtype=np.dtype("l"))   # C long
        z = np.zeros(max(1, self.signature.n_algebraic))
        sol = CSolution()
        args = (t0, t1, _ptr(y0), _ptr(p), _ptr(counts), _ptr(ut), _ptr(uv), _ptr(z), rtol,
                _ptr(atol_v), max_step, fs, n_eval, _ptr(te))
        if method == "BDF":
            opts = _bdf_options(options)
            status = self._lib.bg_integrate_bdf(*args, _ptr(opts), ctypes.byref(sol))
        else:
            status = self._lib.bg_integrate_rk45(*args, ctypes.byref(sol))
        try:
            k = sol.n
            if k:
                t = np.ctypeslib.as_array(sol.t, shape=(k,)).copy()
                y = np.ctypeslib.as_array(sol.y, shape=(k, n)).T.copy()
            else:
                t, y = np.empty(0), np.empty((n, 0))
        finally:
            self._lib.bg_free_solution(ctypes.byref(sol))
        if status == -2:
            # An RHS failure is an exception in the Python loop too.
            try:
                self._check(sol.rhs_code, sol.t_last)
            except SimulationError as exc:
                raise SimulationError(f"simulating '{self.signature.name}' failed at "
                                      f"t = {sol.t_last:g}: {exc}", status=-2,
                                      t=sol.t_last) from None
        message = STATUS_MESSAGES.get(status, _MORE_STATUS.get(status, f"status {status}"))
        nonfinite = (int(sol.bad_state), float(sol.t_bad)) if sol.bad_state >= 0 else None
        return SimpleNamespace(t=t, y=y, nfev=int(sol.nfev), njev=int(sol.njev),
                               nlu=int(sol.nlu), nsteps=int(sol.nsteps),
                               nrejected=int(sol.nrejected), status=int(status),
                               message=message, success=status >= 0, t_last=sol.t_last,
                               path=f"C {method}", nonfinite=nonfinite)

    # -- switching efforts and history values -------------------------------------
    def _vectors(self, x, u, p):
        return (np.ascontiguousarray(x, dtype=np.float64),
                np.ascontiguousarray(u if np.size(u) else np.zeros(1), dtype=np.float64),
                np.ascontiguousarray(p, dtype=np.float64))

    def internals(self, t, x, u, p):
        sig = self.signature
        ns, nd, na = len(sig.switching), sig.n_delays, sig.n_algebraic
        if not (ns or nd):
            return NumericModel.internals(self.numpy_model, t, x, u, p)
        x, u, p = self._vectors(x, u, p)
        rc = self._lib.bg_internals(float(t), _ptr(x), _ptr(u), _ptr(p), self._zp,
                                    _ptr(self._s_buf), _ptr(self._h_buf))
        if rc:
            self._check(rc, t)
        z = np.empty(0) if not na else self._z[:na].copy()
        v = self.velocities(t, x, u, p)
        return z, v, self._s_buf[:ns].copy(), self._h_buf[:nd].copy()

    def internals_along(self, t, x, u_of_t, p):
        sig = self.signature
        ns, nd = len(sig.switching), sig.n_delays
        t = np.ascontiguousarray(t, dtype=np.float64)
        k = t.size
        if not (ns or nd):
            return np.empty((0, k)), np.empty((0, k))
        xs = np.ascontiguousarray(np.asarray(x, dtype=float).T)
        us = (np.ascontiguousarray(np.array([u_of_t(ti) for ti in t]), dtype=np.float64)
              if sig.input_names else np.zeros((k, 1)))
        S, H = np.empty((k, max(ns, 1))), np.empty((k, max(nd, 1)))
        p = np.ascontiguousarray(p, dtype=np.float64)
        rc = self._lib.bg_internals_many(k, _ptr(t), _ptr(xs), _ptr(us), _ptr(p), self._zp,
                                         _ptr(S), _ptr(H))
        if rc:
            self._check(rc, float("nan"))
        return S[:, :ns].T.copy(), H[:, :nd].T.copy()

    def history_reset(self, t0, x0, u0, p):
        if self.signature.n_delays:
            x, u, p = self._vectors(x0, u0, p)
            rc = self._lib.bg_history_reset(float(t0), _ptr(x), _ptr(u), _ptr(p))
            if rc:
                self._check(rc, t0)

    def history_push(self, t, x, u, p, dx=None):
        if self.signature.n_delays:
            dx = self.rhs(t, x, u, p) if dx is None else np.ascontiguousarray(dx, dtype=float)
            x, u, p = self._vectors(x, u, p)
            if self._lib.bg_history_push(float(t), _ptr(x), _ptr(u), _ptr(p), _ptr(dx)):
                raise SimulationError("out of memory while recording the history")

    def history_overran(self, t, x, u, p):
        if not self.signature.n_delays:
            return False
        x, u, p = self._vectors(x, u, p)
        return bool(self._lib.bg_history_overran(float(t), _ptr(x), _ptr(u), _ptr(p)))

    # -- along trajectories -----------------------------------------------------------
    def evaluate(self, names, t, x, u_of_t, p, internals=None):
        """Named quantities (``"H"`` or outputs) along a trajectory ``x`` (n, k).

        The velocities come from the compiled ``bg_velocities`` (one C call per
        time point); only the vectorised output expressions are generated in
        Python, so that no numpy model (code generation of the whole right-hand
        side) is built. Models with algebraic unknowns use the numpy model.
        """
        sig = self.signature
        if sig.n_algebraic or (sig.n_velocities and self._c_vel is None):
            return self.numpy_model.evaluate(names, t, x, u_of_t, p, internals)
        from .model import apply_outputs
        fn = self._outputs(names)
        t = np.asarray(t, dtype=float)
        k = t.size
        x = np.asarray(x, dtype=float)
        nu, nv = len(sig.input_names), sig.n_velocities
        U = np.array([u_of_t(ti) for ti in t]).T if nu else np.empty((0, k))
        V = np.empty((nv, k))
        if nv:
            p = np.ascontiguousarray(p, dtype=np.float64)
            xs = np.ascontiguousarray(x.T)
            us = np.ascontiguousarray(U.T) if nu else np.zeros((k, 1))
            vs = np.empty((k, nv))
            for j in range(k):
                rc = self._c_vel(float(t[j]), xs[j].ctypes.data, us[j].ctypes.data,
                                 p.ctypes.data, self._zp, vs[j].ctypes.data)
                if rc:
                    self._check(rc, float(t[j]))
            V = vs.T
        Z = np.empty((0, k))
        if internals is None and (sig.switching or sig.n_delays):
            internals = self.internals_along(t, x, u_of_t, p)
        S, H = internals if internals is not None else (None, None)
        return apply_outputs(fn, names, t, x, U, p, V, Z, S, H)

    def _outputs(self, names):
        """The output function of ``names``: in memory, else its source from the
        cache beside the library (so that a warm start evaluates outputs without
        loading the equations, i.e. without SymPy), else generated and stored."""
        key = tuple(names)
        fn = self._output_fns.get(key)
        if fn is not None:
            return fn
        from .model import compile_outputs, output_source
        build = self.build
        use_cache = getattr(build, "use_cache", False) and not getattr(build, "temporary", False)
        parts = ("outputs", build.key, key)
        hit, source = (_cache.load_entry(parts, getattr(build, "cache_root", None),
                                         folder="outputs") if use_cache else (False, None))
        if not hit or not isinstance(source, str):
            source = output_source(self.equations, names)
            if use_cache:
                _cache.store_entry(parts, source, getattr(build, "cache_root", None),
                                   folder="outputs")
        fn = self._output_fns[key] = compile_outputs(source, self.signature.name)
        return fn

    def velocities(self, t, x, u, p):
        """Solve ``M v = b`` at one state (compiled when possible)."""
        sig = self.signature
        if not sig.n_velocities:
            return np.empty(0)
        if self._c_vel is None or sig.n_algebraic:
            return self.numpy_model.velocities(t, x, u, p)
        x = np.ascontiguousarray(x, dtype=np.float64)
        u = np.ascontiguousarray(u if np.size(u) else np.zeros(1), dtype=np.float64)
        p = np.ascontiguousarray(p, dtype=np.float64)
        v = np.empty(sig.n_velocities)
        rc = self._c_vel(float(t), _ptr(x), _ptr(u), _ptr(p), self._zp, _ptr(v))
        if rc:
            self._check(rc, t)
        return v

    def mass_matrix(self, t, x, u, p):
        return self.numpy_model.mass_matrix(t, x, u, p)


def compiled_model(eqs, use_cache=True, cflags=DEFAULT_CFLAGS, cache_root=None,
                   jacobian="auto", structure_key=None, mass_solve="auto"):
    """The compiled model of ``eqs``; the numpy model, with one
    :class:`CompilerWarning`, when no C compiler is available.

    Parameters
    ----------
    eqs : StateEquations
    use_cache : bool
        Reuse (and store) the compiled library in the on-disk cache.
    cflags : tuple of str
        Compiler flags (part of the cache key).
    cache_root : path, optional
        Overrides :func:`bondgraph.cache.store.cache_dir`.
    jacobian : {"auto", "analytic", "fd"}
        How ``jacobian()`` is generated (see :func:`~bondgraph.numeric.ccode.c_source`);
        also ``"fd1"`` (forward differences, half the cost of ``"fd"``).
    structure_key : str, optional
        A key identifying ``eqs`` (see :func:`build_library`), to skip hashing them.
    mass_solve : {"auto", "dense", "schur", "schur-solve", "schur-monomial"}
        How the C code solves ``M v = b`` (:func:`bondgraph.numeric.cmass.mass_plan`).
    """
    if find_compiler() is None:
        warnings.warn("no C compiler found (looked for $BONDGRAPH_CC, $CC, cc, gcc, "
                      "clang); using the numpy backend instead. Install a C compiler "
                      "for the compiled backend.", CompilerWarning, stacklevel=3)
        return NumericModel(eqs)
    if jacobian not in ("auto", "analytic", "fd", "fd1"):
        raise ParameterError(f"jacobian = {jacobian!r}; expected 'auto', 'analytic' or 'fd' "
                             f"(or 'fd1': forward differences)")
    from .cmass import MASS_SOLVES
    if mass_solve not in MASS_SOLVES:
        raise ParameterError(f"mass_solve = {mass_solve!r}; expected one of "
                             f"{list(MASS_SOLVES)}")
    return CompiledModel(eqs, build_library(eqs, tuple(cflags), use_cache, cache_root,
                                            jacobian, structure_key, mass_solve))
