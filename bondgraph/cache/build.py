"""Cached builds: a model factory's graph, state equations and numeric model,
derived, generated and compiled once, then loaded from the model cache.

A model factory (a function of options returning a :class:`~bondgraph.BondGraph`)
can be slow to build and derive — a drill string runs seconds of symbolic
energy assembly before :func:`~bondgraph.derive_equations` starts, and the
compiler after it. :func:`cached_build` does the whole pipeline once per
distinct input and serves later calls, in this or another process, from the
model cache (:mod:`bondgraph.cache.store`)::

    factory(**options) ─► derive_equations ─► numeric_model(backend)
          │                      │                    │
          └── payload(graph) ────┴── pickled, signed ─┴── compiled library, signed

What the cache key holds
------------------------
The equations are stored under a SHA-256 of

* the factory's name (``module.function``, or ``name=``),
* the options (``key_options=``, default the options themselves: numbers,
  strings, booleans, None, SymPy objects and tuples, lists and dicts of them),
* a SHA-256 of the source files the equations are derived by: the factory's
  module, the ``sources=`` given (modules, module names — a package means
  all its ``.py`` files — or paths), and the library's own graph, causality,
  element and equation modules (every module of ``bondgraph`` outside
  ``numeric`` and ``export``), so that editing any of them invalidates it,
* the library version and the cache format.

The compiled library is keyed on the same digest plus the generator, the
compiler and its flags (:func:`bondgraph.numeric.compiled.build_library`),
so a warm start hashes no equations. What is loaded is checked first
(:mod:`bondgraph.cache.trust`): a folder or file that is not private
to the user, or that does not carry this user's HMAC tag, is never loaded.

What a warm start loads
-----------------------
Three entries are stored under the key::

    equations   StateEquations and payload      (SymPy objects: 0.5 s to import
                                                 SymPy and unpickle, 18-DOF string)
    signature   EquationSignature and payload   (plain data)
    compiled    the library                     (opened with ctypes)

With the compiled backend a warm start reads the signature and the library
only: the numeric model runs from them, and :attr:`CachedBuild.equations`
is a :class:`~bondgraph.state_equations.LazyEquations` that unpickles the
equations entry (importing SymPy) the first time an expression is asked for
(outputs along a trajectory, exports, analysis). Neither SymPy nor networkx
is imported until then, provided the payload holds no SymPy objects
(:class:`Deferred` keeps some out of it). Other backends load the equations
entry at once, as they generate code from it.

The payload
-----------
Post-processing often needs something from the graph (a geometry, the gains
of a controller) but not the graph itself, which a warm start must not
rebuild. ``payload(graph)`` returns that light, picklable object; it is stored
with the equations and returned as :attr:`CachedBuild.payload`.
"""

import glob
import hashlib
import importlib.util
import os
import pickle
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..exceptions import ParameterError
from ..state_equations import EquationSignature, LazyEquations

__all__ = ["cached_build", "CachedBuild", "Deferred", "source_hash", "default_backend",
           "BACKEND_CHOICES"]

#: Version of what :func:`cached_build` stores; bump to invalidate its entries.
BUILD_FORMAT = 1
#: Values of ``backend=``: ``"auto"`` (:func:`default_backend`), a backend of
#: :data:`bondgraph.numeric.BACKENDS`, or False/None (equations only).
BACKEND_CHOICES = ("auto", "compiled", "numpy", False, None)

_CORE = Path(__file__).resolve().parent.parent
#: The cache folder of the signature entries.
_SIGNATURES = "signatures"


@dataclass(frozen=True)
class CachedBuild:
    """What :func:`cached_build` returns.

    Attributes
    ----------
    equations : StateEquations
        A :class:`~bondgraph.state_equations.LazyEquations` on a warm start
        with the compiled backend (loaded on first use; see the module docstring).
    numeric : NumericModel or None
        None when ``backend`` is False.
    payload : object
        ``payload(graph)`` (None without a payload function).
    graph : BondGraph or None
        The graph, when it was built in this call (None on a warm start).
    from_cache : bool
        The equations (and payload) came from the cache.
    library_from_cache : bool or None
        The compiled library came from the cache (None for other backends).
    backend : str or False
    key : str
        The digest the equations are stored under.
    seconds : dict
        Wall time per stage: ``graph``, ``derive`` (cold builds only),
        ``equations`` (the whole equation stage), ``numeric``.
    total : float
        Wall time of the call [s].
    """
    equations: object
    numeric: object
    payload: object
    graph: object = field(repr=False)
    from_cache: bool
    library_from_cache: object
    backend: object
    key: str
    seconds: dict
    total: float


def default_backend():
    """``"compiled"`` when a C compiler is found, else ``"numpy"``.

    The compiled backend agrees with numpy to 1e-12 (tests), needs no package
    beyond the standard library, and is 10-1000x faster per simulated second;
    without a compiler nothing is lost but speed, and no warning is given.
    """
    from ..numeric.compiled import find_compiler
    return "compiled" if find_compiler() is not None else "numpy"


def cached_build(factory, options=None, *, sources=(), backend="auto", payload=None,
                 name=None, key_options=None, use_cache=True, cache_root=None,
                 numeric_options=None):
    """Build (or load from the model cache) a factory's equations and numeric model.

    Parameters
    ----------
    factory : callable
        ``factory(**options)`` returns the BondGraph. With the cache on it must
        be a module-level function (its name is part of the key), or ``name``
        must be given.
    options : dict, optional
        Passed to the factory.
    sources : sequence
        What else the graph is built by, beyond the factory's own module and
        the core: modules, module names (``"components"``: a package, all its
        ``.py`` files) or paths of files and folders. Their content is hashed
        into the key.
    backend : {"auto", "compiled", "numpy"} or False
        ``"auto"``: :func:`default_backend`; False (or None): equations only.
    payload : callable, optional
        ``payload(graph)`` returns a light, picklable object stored with the
        equations (see the module docstring).
    name : str, optional
        The factory's name in the key (default ``module.qualname``).
    key_options : dict, optional
        What identifies the options in the key, when that is not the options
        themselves (e.g. an option that is a Python function the equations do
        not depend on, such as a set-point signal: map it to a marker).
    use_cache : bool
        False: build everything in this call and store nothing.
    cache_root : path, optional
        Overrides ``$BONDGRAPH_CACHE_DIR``.
    numeric_options : dict, optional
        Passed to :func:`bondgraph.numeric.numeric_model` (for the compiled
        backend, e.g. ``jacobian="fd1"``; they are part of the library's key).

    Returns
    -------
    CachedBuild

    Raises
    ------
    ParameterError
        For an unknown backend, an option that cannot be part of a key, or an
        anonymous factory with the cache on.

    Examples
    --------
    A factory module of one's own (``mymodels/pendulum.py``)::

        from bondgraph import BondGraph, ICField, Se, cached_build

        def build(n_links=2, damping=0.1):
            bg = BondGraph("pendulum")
            ...                                  # elements, bonds, outputs
            return bg

        def load(**options):
            got = cached_build(build, options, sources=["mymodels.links"],
                               payload=lambda graph: {"links": graph["arm"].coord_names})
            return got.equations, got.numeric, got.payload

    The first call builds, derives and compiles (seconds for a big model); later
    calls with the same options, in any process, load the signed entries.

    >>> from bondgraph.cache.build import cached_build
    >>> from bondgraph_models.demo import msd
    >>> got = cached_build(msd, {"k": 2.0}, backend="numpy", use_cache=False)
    >>> got.equations.state_names
    ('p_mass', 'q_spring')
    >>> got.numeric.backend, got.from_cache
    ('numpy', False)
    """
    from ..version import __version__
    from ..numeric.backends import BACKENDS, numeric_model
    from .store import cached_model, digest, load_entry, store_entry
    t0 = time.perf_counter()
    options = dict(options or {})
    if backend in ("auto",):
        backend = default_backend()
    elif backend is None:
        backend = False
    if backend is not False and backend not in BACKENDS:
        raise ParameterError(f"backend = {backend!r}; expected 'auto', one of "
                             f"{sorted(BACKENDS)}, or False (equations only)")
    if not callable(factory):
        raise ParameterError(f"factory = {factory!r}; expected a function returning a "
                             f"BondGraph")
    times = {}
    key = None
    if use_cache:
        ident = name or _factory_name(factory)
        key = digest("cached_build", BUILD_FORMAT, __version__, ident,
                     source_hash(_with_module(sources, factory)),
                     _key_value(options if key_options is None else key_options,
                                "options"))

    def build_payload():
        from ..build_stages import stage
        t = time.perf_counter()
        stage("graph")
        graph = factory(**options)
        if not hasattr(graph, "flatten"):
            raise ParameterError(f"the factory {_factory_name(factory, strict=False)} "
                                 f"returned {type(graph).__name__}; expected a BondGraph")
        times["graph"] = time.perf_counter() - t
        t = time.perf_counter()
        stage("derivation")
        eqs = derive_equations(graph)
        times["derive"] = time.perf_counter() - t
        return dict(equations=eqs, payload=payload(graph) if payload else None,
                    graph=graph)

    def load_stored():
        return cached_model((key,), _without_graph(build_payload), root=cache_root,
                            use_cache=use_cache)

    light_key = ("cached_build.signature", key)
    light = _light_entry(load_entry(light_key, cache_root, folder=_SIGNATURES)) \
        if use_cache and backend == "compiled" else None
    if light is not None:
        signature, stored_payload = light
        eqs = LazyEquations(signature, lambda: load_stored()["equations"])
        hit, graph = True, None
    else:
        stored = load_stored()
        hit = cached_model.last_hit
        eqs, graph, stored_payload = stored["equations"], stored.get("graph"), \
            stored["payload"]
        if use_cache:
            store_entry(light_key, {"signature": eqs.signature, "payload": stored_payload},
                        cache_root, folder=_SIGNATURES)
    times["equations"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    num = None
    if backend is not False:
        kw = dict(numeric_options or {})
        if backend == "compiled":
            kw.setdefault("use_cache", use_cache)
            kw.setdefault("cache_root", cache_root)
            if use_cache:
                kw.setdefault("structure_key", digest("cached_build.numeric", key))
        num = numeric_model(eqs, backend=backend, **kw)
    times["numeric"] = time.perf_counter() - t1
    from ..build_stages import stage
    stage(None)                 # the build is complete: its stages' times
    build_info = getattr(num, "build", None)
    return CachedBuild(equations=eqs, numeric=num, payload=stored_payload, graph=graph,
                       from_cache=hit, backend=getattr(num, "backend", backend),
                       library_from_cache=getattr(build_info, "from_cache", None),
                       key=key or "", seconds=times, total=time.perf_counter() - t0)


def derive_equations(graph):
    """:func:`bondgraph.equations.derive_equations`, imported when a build
    needs it (SymPy and networkx: a warm start does not).

    Parameters
    ----------
    graph : BondGraph
    """
    from ..equations import derive_equations as derive
    return derive(graph)


def _light_entry(found):
    """``(signature, payload)`` of a signature entry, or None (a miss, or an
    entry of another shape: rebuilt from the equations entry)."""
    hit, value = found
    if hit and isinstance(value, dict) \
            and isinstance(value.get("signature"), EquationSignature):
        return value["signature"], value.get("payload")
    return None


class Deferred:
    """A part of a payload that is unpickled only when asked for.

    ``Deferred(value).value`` is ``value``. Pickled, it holds ``value`` as
    bytes (a pickle inside the signed entry, so checked with it), unpickled on
    the first ``.value``: a payload can carry SymPy expressions (a bit's
    position, for outputs) without a warm start importing SymPy to load it.

    Parameters
    ----------
    value : object
        Picklable.

    Examples
    --------
    >>> import pickle
    >>> d = pickle.loads(pickle.dumps(Deferred({"x": 1.5})))
    >>> d.value
    {'x': 1.5}
    """

    def __init__(self, value: object) -> None:
        self._value, self._blob = value, None

    @property
    def value(self):
        """The value (unpickled on first access)."""
        if self._blob is not None:
            self._value, self._blob = pickle.loads(self._blob), None
        return self._value

    def __getstate__(self):
        from .store import _dumps
        return {"blob": self._blob if self._blob is not None else _dumps(self._value)}

    def __setstate__(self, state):
        self._value, self._blob = None, state["blob"]

    def __repr__(self):
        return "Deferred(<not loaded>)" if self._blob is not None else \
            f"Deferred({self._value!r})"


class _WithoutGraph(dict):
    """The stored dict: pickled without the graph (rebuilt, if needed, by the
    caller), returned with it from the call that built it."""

    def __reduce__(self):
        return dict, ({k: v for k, v in self.items() if k != "graph"},)


def _without_graph(build_payload):
    def build():
        return _WithoutGraph(build_payload())
    build.__qualname__ = f"cached_build of {build_payload.__qualname__}"
    return build


def _factory_name(factory, strict=True):
    module = getattr(factory, "__module__", None)
    qual = getattr(factory, "__qualname__", None) or getattr(factory, "__name__", None)
    if strict and (not module or not qual or "<" in qual):
        raise ParameterError(
            f"the factory {factory!r} has no stable name ({module}.{qual}); give "
            f"name='...' (it identifies the factory in the cache key) or use_cache=False")
    return f"{module}.{qual}"


def _with_module(sources, factory):
    module = getattr(factory, "__module__", None)
    extra = [module] if module and module in sys.modules \
        and getattr(sys.modules[module], "__file__", None) else []
    return tuple(sources) + tuple(extra)


def _key_value(value, where):
    """``value`` as something :func:`~bondgraph.cache.store.digest` hashes
    stably; ParameterError for what it cannot (a function, an object)."""
    sympy = sys.modules.get("sympy")        # a SymPy object means SymPy is imported
    if value is None or isinstance(value, (bool, int, float, str)) \
            or (sympy is not None and isinstance(value, sympy.Basic)):
        return value
    if isinstance(value, (tuple, list)):
        return tuple(_key_value(v, f"{where}[{i}]") for i, v in enumerate(value))
    if isinstance(value, dict):
        return {str(k): _key_value(v, f"{where}[{k!r}]") for k, v in value.items()}
    raise ParameterError(
        f"{where} = {value!r:.60} ({type(value).__name__}) cannot be part of a cache key; "
        f"expected numbers, strings, booleans, None, SymPy objects or containers of them. "
        f"Give key_options= with a marker for it (if the equations do not depend on it), "
        f"or use_cache=False")


# -- source hashing ----------------------------------------------------------------------
_HASHES = {}


def source_hash(sources=()):
    """SHA-256 (hex, 16 digits) of the files of ``sources`` and of the core's
    symbolic layers, by path and content (memoised per process).

    Parameters
    ----------
    sources : sequence
        Modules, module names (a package: all its ``.py`` files, recursively)
        or paths of files and folders (a folder: its ``.py`` files).
    """
    spec = tuple(getattr(s, "__name__", None) if hasattr(s, "__file__") else str(s)
                 for s in sources)
    if spec not in _HASHES:
        files = set(_core_files())
        for s in sources:
            files.update(_files_of(s))
        h = hashlib.sha256()
        for f in sorted(files):
            h.update(_display(f).encode() + b"\0")
            h.update(f.read_bytes() + b"\0")
        _HASHES[spec] = h.hexdigest()[:16]
    return _HASHES[spec]


def _core_files():
    return [f for f in _CORE.rglob("*.py")
            if f.relative_to(_CORE).parts[0] not in ("numeric", "export", "drawing", "modelfile")]


def _display(path):
    # Paths relative to a sys.path entry when possible, so that the same
    # sources in another checkout hash alike.
    for base in (_CORE.parent, Path.cwd()):
        try:
            return str(path.relative_to(base))
        except ValueError:
            continue
    return str(path)


def _files_of(source):
    if hasattr(source, "__file__"):
        return _module_files(source.__name__, source)
    text = os.fspath(source)
    if os.sep in text or (os.altsep and os.altsep in text) or text.endswith(".py") \
            or any(c in text for c in "*?["):
        found = [Path(p).resolve() for p in glob.glob(text, recursive=True)]
        if not found:
            raise ParameterError(f"sources: {text!r} matches no file")
        out = []
        for p in found:
            out.extend(sorted(p.rglob("*.py")) if p.is_dir() else [p])
        return out
    return _module_files(text, None)


def _module_files(name, module):
    try:
        spec = importlib.util.find_spec(name) if module is None else module.__spec__
    except (ImportError, ValueError):
        spec = None
    if spec is None:
        file = getattr(module, "__file__", None)
        if file:
            return [Path(file).resolve()]
        raise ParameterError(f"sources: cannot find the module {name!r}")
    if spec.submodule_search_locations:
        return [f.resolve() for loc in spec.submodule_search_locations
                for f in sorted(Path(loc).rglob("*.py"))]
    if spec.origin and os.path.isfile(spec.origin):
        return [Path(spec.origin).resolve()]
    raise ParameterError(f"sources: the module {name!r} has no source file")
