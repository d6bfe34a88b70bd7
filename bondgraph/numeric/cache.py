"""An on-disk cache of built models, so that a big model is derived, generated
and compiled once.

Two kinds of entry live under :func:`cache_dir` (``$BONDGRAPH_CACHE_DIR``,
else ``$XDG_CACHE_HOME/bondgraph``, else ``~/.cache/bondgraph``)::

    compiled/<key>/model.c            generated C source
    compiled/<key>/model-<sha>.so     shared library (named by its hash, so that
                                      a rebuilt library is never confused with a
                                      stale one already loaded by this process)
    compiled/<key>/meta.json          key, versions, flags, SHA-256 of both files
    equations/<key>.pickle            pickled StateEquations (or any result)
    equations/<key>.json              its SHA-256 and key

Keys are SHA-256 digests of the model's structure (:func:`equations_key`: the
srepr of every compiled expression, written in code names so that dummy
symbols do not change it), the build options, the library version and the
compiler and its flags. An entry is used only if its metadata parses, names the
same key, and every file's SHA-256 matches: a truncated or edited file is
rebuilt, never loaded. Every file is written to a temporary name in its final
directory and moved into place with :func:`os.replace`, metadata last, so a
reader sees a complete entry or none.

Pickles are loaded only from this cache, which the user owns; do not point
``BONDGRAPH_CACHE_DIR`` at a directory others can write.
"""

import hashlib
import json
import os
import pickle
import re
import tempfile
import warnings
from pathlib import Path

import sympy

from ..exceptions import CacheError

__all__ = ["cache_dir", "CacheWarning", "equations_key", "graph_key", "digest",
           "cached_model", "load_library_entry", "store_library_entry"]

#: Version of the cache layout; bump to invalidate every entry.
CACHE_FORMAT = 1


class CacheWarning(UserWarning):
    """The cache could not be read or written; the model was built without it."""


def cache_dir():
    """The cache root (created on first write, not here)."""
    env = os.environ.get("BONDGRAPH_CACHE_DIR")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "bondgraph"


def digest(*parts):
    """SHA-256 hex digest of ``parts`` (strings, numbers, tuples, SymPy objects)."""
    h = hashlib.sha256()
    for part in parts:
        h.update(_canonical(part).encode())
        h.update(b"\x00")
    return h.hexdigest()


def _canonical(obj):
    if isinstance(obj, sympy.Basic):
        return sympy.srepr(obj)
    if isinstance(obj, dict):
        items = sorted(((_canonical(k), _canonical(v)) for k, v in obj.items()))
        return "{" + ",".join(f"{k}:{v}" for k, v in items) + "}"
    if isinstance(obj, (list, tuple)):
        return "(" + ",".join(_canonical(o) for o in obj) + ")"
    if isinstance(obj, float):
        return repr(obj)
    return f"{type(obj).__name__}:{obj!s}"


def equations_key(eqs):
    """Structural hash of what is compiled from ``eqs``: the names, and the
    srepr of the right-hand side, mass matrix, momenta and residuals."""
    def canon(m):
        # Dummies print their process-specific index; their names (bond
        # variables, unique in a model) are what identifies them.
        return None if m is None else _DUMMY_INDEX.sub("", sympy.srepr(m))
    # The order of the algebraic unknowns may change from one derivation to the
    # next (it follows set iteration); it is internal to the generated code, so
    # the key ignores the order of the residuals.
    residuals = () if eqs.residuals is None else tuple(sorted(canon(r) for r in eqs.residuals))
    # Switching efforts and history values are compiled too (their laws, flows,
    # delays and offsets).
    extra = tuple(canon(sympy.Tuple(sw.symbol, sw.flow, sw.slip, sw.static, sw.band))
                  for sw in getattr(eqs, "switching", ())) + \
        tuple(canon(sympy.Tuple(d.symbol, d.expr, d.lag, d.along, d.initial))
              for d in getattr(eqs, "delays", ()))
    return digest(eqs.name, eqs.state_names, eqs.input_names, eqs.parameter_names,
                  tuple(s.name for s in eqs.velocities),
                  tuple(sorted(z.name for z in eqs.algebraic)),
                  canon(eqs.rhs), canon(eqs.mass_matrix), canon(eqs.momenta), residuals,
                  *extra)


_DUMMY_INDEX = re.compile(r", dummy_index=\d+")


def graph_key(graph):
    """Structural hash of a bond graph: every element's class, name, ports,
    expressions and defaults, and every bond. Dummy symbols inside element laws
    are numbered in order of appearance, so the hash is the same in every
    Python process."""
    flat = graph.flatten() if hasattr(graph, "flatten") else graph
    dummies = {}

    def canon(expr):
        expr = sympy.sympify(expr)
        for d in sorted(expr.atoms(sympy.Dummy), key=lambda d: d.dummy_index):
            dummies.setdefault(d, sympy.Symbol(f"_dummy{len(dummies)}"))
        return expr.xreplace(dummies)
    parts = [flat.name]
    for name, el in flat.elements.items():
        parts.append((type(el).__module__, type(el).__name__, name, tuple(el._ports),
                      tuple(canon(e) for e in el.expressions()),
                      {str(k): v for k, v in getattr(el, "defaults", {}).items()}))
    parts.append(tuple((str(b.tail), str(b.head)) for b in flat.bonds))
    parts.append(tuple(sorted((k, canon(v)) for k, v in flat.outputs.items())))
    return digest(*parts)


# -- files ------------------------------------------------------------------------
def _sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _atomic_write(path, data):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def load_library_entry(key, root=None):
    """``(library path, C source, meta)`` of a valid compiled entry, or None.

    Raises nothing for a missing entry; a corrupt or stale one (bad JSON, other
    key, missing file, SHA-256 mismatch) also gives None, so that it is rebuilt.
    """
    entry = Path(root or cache_dir()) / "compiled" / key
    try:
        meta = json.loads((entry / "meta.json").read_text())
        if meta.get("key") != key or meta.get("format") != CACHE_FORMAT:
            return None
        lib = entry / meta["library"]
        src = entry / "model.c"
        if _sha256_file(lib) != meta["library_sha256"]:
            return None
        source = src.read_bytes()
        if hashlib.sha256(source).hexdigest() != meta["source_sha256"]:
            return None
        return lib, source.decode(), meta
    except (OSError, ValueError, KeyError, TypeError, UnicodeDecodeError):
        return None


def store_library_entry(key, source, built_library, info, root=None):
    """Move a freshly built library into the cache; returns its cached path."""
    entry = Path(root or cache_dir()) / "compiled" / key
    entry.mkdir(parents=True, exist_ok=True)
    data = Path(built_library).read_bytes()
    sha = hashlib.sha256(data).hexdigest()
    name = f"model-{sha[:16]}.so"
    src = source.encode()
    _atomic_write(entry / "model.c", src)
    _atomic_write(entry / name, data)
    meta = dict(info, key=key, format=CACHE_FORMAT, library=name, library_sha256=sha,
                source_sha256=hashlib.sha256(src).hexdigest())
    _atomic_write(entry / "meta.json", json.dumps(meta, indent=1, sort_keys=True).encode())
    for old in entry.glob("model-*.so"):
        if old.name != name:
            try:
                old.unlink()
            except OSError:
                pass
    return entry / name


def cached_model(key_parts, build_fn, root=None, use_cache=True):
    """``build_fn()``, or its pickled result from an earlier call with the same key.

    Parameters
    ----------
    key_parts : tuple
        Everything the result depends on (a factory's name and arguments, or
        :func:`graph_key` of a graph, and options). The library version is added.
    build_fn : callable
        Builds the result (e.g. ``lambda: derive_equations(graph)``).
    root : path, optional
        Cache root; default :func:`cache_dir`.
    use_cache : bool
        False: just call ``build_fn``.

    Returns
    -------
    object
        The result; ``cached_model.last_hit`` tells whether it came from disk.

    Examples
    --------
    >>> eqs = cached_model(("torsional_chain", 50), lambda: derive_equations(
    ...     torsional_chain(50)))                                  # doctest: +SKIP
    """
    from .. import __version__
    if not use_cache:
        cached_model.last_hit = False
        return build_fn()
    key = digest("equations", CACHE_FORMAT, __version__, tuple(key_parts))
    folder = Path(root or cache_dir()) / "equations"
    blob, meta_path = folder / f"{key}.pickle", folder / f"{key}.json"
    try:
        meta = json.loads(meta_path.read_text())
        data = blob.read_bytes()
        if meta.get("key") == key and hashlib.sha256(data).hexdigest() == meta["sha256"]:
            value = pickle.loads(data)
            cached_model.last_hit = True
            return value
    except (OSError, ValueError, KeyError, TypeError, pickle.UnpicklingError, EOFError,
            AttributeError, ImportError):
        pass  # missing or unusable: rebuilt below
    value = build_fn()
    cached_model.last_hit = False
    try:
        data = _dumps(value)
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        warnings.warn(f"the result of {build_fn!r} cannot be pickled ({exc}); it is not "
                      f"cached", CacheWarning, stacklevel=2)
        return value
    try:
        _atomic_write(blob, data)
        _atomic_write(meta_path, json.dumps({"key": key, "sha256":
                                             hashlib.sha256(data).hexdigest()}).encode())
    except OSError as exc:
        warnings.warn(f"cannot write the model cache at {folder} ({exc}); set "
                      f"BONDGRAPH_CACHE_DIR to a writable directory", CacheWarning,
                      stacklevel=2)
    return value


cached_model.last_hit = False


def _unevaluated(cls, args):
    return cls(*args, evaluate=False)


class _Pickler(pickle.Pickler):
    """Pickles ``Max``/``Min`` so that they are rebuilt unevaluated: their
    constructors search the arguments for redundancies (factor_terms, zero
    tests), which was 70 % of a warm start of the drill string (32 contact laws)."""

    def reducer_override(self, obj):
        if isinstance(obj, (sympy.Max, sympy.Min)):
            return _unevaluated, (type(obj), obj.args)
        return NotImplemented


def _dumps(value):
    import io
    buf = io.BytesIO()
    _Pickler(buf, protocol=pickle.HIGHEST_PROTOCOL).dump(value)
    return buf.getvalue()


def _check_entry(path):
    """Raise CacheError if ``path`` is not a valid compiled entry (for tools)."""
    key = Path(path).name
    if load_library_entry(key, Path(path).parent.parent) is None:
        raise CacheError(f"cache entry {path} is corrupt or stale")
