"""An on-disk cache of built models, so that a big model is derived, generated
and compiled once.

Two kinds of entry live under :func:`cache_dir` (``$BONDGRAPH_CACHE_DIR``,
else ``$XDG_CACHE_HOME/bondgraph``, else ``~/.cache/bondgraph``)::

    compiled/<key>/model.c            generated C source
    compiled/<key>/model-<sha>.so     shared library (named by its hash, so that
                                      a rebuilt library is never confused with a
                                      stale one already loaded by this process)
    compiled/<key>/meta.json          key, versions, flags, HMAC of both files
    equations/<key>.pickle            pickled StateEquations (or any result:
                                      :func:`cached_model`, :func:`store_entry`)
    equations/<key>.json              its HMAC and key
    signatures/<key>.pickle, .json    the same for the signatures of cached builds
                                      (:mod:`bondgraph.cache.build`)
    outputs/<key>.pickle, .json       the same for the output source generated
                                      beside a compiled library

Keys are SHA-256 digests of the model's structure (:func:`equations_key`: the
srepr of every compiled expression, written in code names so that dummy
symbols do not change it), the build options, the library version and the
compiler and its flags. An entry is used only if its metadata parses, names the
same key, and every file carries a valid HMAC-SHA256 tag under this user's
secret key over its kind, its key and its bytes
(:func:`~bondgraph.cache.trust.sign_entry`; :mod:`bondgraph.cache.trust`:
what the cache trusts, and why a planted pickle or library is never loaded):
a truncated, edited or foreign file, and an entry copied from another key's
slot, are rebuilt (with one :class:`CacheWarning`), never loaded. Every file
is written to a temporary name in its final directory and moved into place
with :func:`os.replace`, metadata last, so a reader sees a complete entry or
none, and a file is never rewritten in place. A library is not opened from
the cache at all but from a private, sealed copy of the bytes that were
checked (:mod:`bondgraph.cache.library`), so that a cache file truncated or
replaced later cannot touch a process that has it loaded.
"""

import contextlib
import hashlib
import json
import os
import pickle
import re
import sys
from pathlib import Path

from ..atomic import atomic_write
from ..exceptions import CacheError
from .trust import (CacheWarning, ensure_private_dir, read_trusted, sign_entry,
                    trusted_root, verify_entry, warn_once)

__all__ = ["cache_dir", "CacheWarning", "equations_key", "graph_key", "digest",
           "cached_model", "load_entry", "store_entry", "load_library_entry",
           "store_library_entry", "library_tag", "building"]

#: Version of the cache layout; bump to invalidate every entry.
#: 2: HMAC-SHA256 tags under the user's key instead of plain SHA-256.
#: 3: the tags cover the entry's kind and key as well as its bytes.
CACHE_FORMAT = 3
_LIBRARY_NAME = re.compile(r"model-[0-9a-f]{16}\.so")


def cache_dir():
    """The configured cache root (created, mode 0700, on first use, not here;
    see :func:`~bondgraph.cache.trust.trusted_root` for what is done
    when it is not private to the user)."""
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
    # SymPy is not imported here: a warm start hashes strings and numbers only,
    # and a SymPy object exists only once SymPy has been imported by someone.
    sympy = sys.modules.get("sympy")
    if sympy is not None and isinstance(obj, sympy.Basic):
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
    import sympy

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
        tuple(canon(sympy.Tuple(d.symbol, d.expr, d.lag, d.along, d.initial,
                                *((sympy.true,) if getattr(d, "running_max", False) else ())))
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
    import sympy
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
def _folder(root, *parts):
    """``root/parts...``, each level created 0700 or checked private; raises
    CacheError naming the folder that is not."""
    path = trusted_root(root or cache_dir())
    for part in parts:
        path = path / part
        problem = ensure_private_dir(path)
        if problem is not None:
            raise CacheError(f"the model cache folder {path} {problem}")
    return path


@contextlib.contextmanager
def building(key, root=None, folder="equations"):
    """Hold the build of cache entry ``key`` (a string key, in ``folder``)
    against other processes: one builds, the others wait and then load what
    it stored (two workers of a sweep, two test workers, two terminals that
    start the same model). An exclusive :func:`fcntl.flock` on a lock file
    in the cache's ``locks`` folder, released by the kernel if the holder
    dies; where
    there is no flock, or the cache cannot be written, nothing is held (each
    process builds, as before).
    """
    try:
        import fcntl
        fd = os.open(_folder(root, "locks") / f"{folder}-{key}.lock",
                     os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o600)
    except (ImportError, OSError, CacheError):
        yield
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        os.close(fd)            # closing releases the lock


def _atomic_write(path, data):
    with atomic_write(path, "wb", private=True) as fh:
        fh.write(data)


def _read_meta(path):
    data = read_trusted(path, max_bytes=1 << 20)
    return None if data is None else json.loads(data)


def _tampered(path):
    warn_once(f"model cache entry {path} fails its integrity check (truncated, tampered "
              f"with, copied from another entry, or signed with another user's key); it "
              f"is not loaded, and is rebuilt")


def _misfiled(path, recorded):
    warn_once(f"model cache entry {path} records the key {str(recorded)[:70]!r}, not the "
              f"key it is filed under (copied from another entry?); it is not loaded, "
              f"and is rebuilt")


#: The kind a compiled entry's files are signed as (:func:`sign_entry`).
_LIBRARY_KIND, _SOURCE_KIND = "compiled:library", "compiled:source"


def _pickle_kind(folder):
    return f"pickle:{folder}"


def load_library_entry(key, root=None):
    """``(library path, C source, meta, library bytes)`` of a valid compiled
    entry, or None.

    Raises nothing for a missing entry; a corrupt, stale or foreign one (bad
    JSON, an older format, missing file, a folder or file not private to the
    user) also gives None, so that it is rebuilt; an entry filed under another
    key, or a tag that does not verify, gives None with one
    :class:`CacheWarning`. The library's bytes are verified here; open those
    bytes (:func:`bondgraph.cache.library.open_library`), not the path, so
    that what runs is what was checked.
    """
    try:
        entry = _folder(root, "compiled", key)
        meta = _read_meta(entry / "meta.json")
        if not isinstance(meta, dict) or meta.get("format") != CACHE_FORMAT:
            return None
        if meta.get("key") != key:
            _misfiled(entry, meta.get("key"))
            return None
        if not _LIBRARY_NAME.fullmatch(str(meta.get("library"))):
            return None
        lib = entry / meta["library"]
        library = read_trusted(lib)
        source = read_trusted(entry / "model.c")
        if library is None or source is None:
            return None
        if not (verify_entry(library, meta.get("library_hmac"), _LIBRARY_KIND, key)
                and verify_entry(source, meta.get("source_hmac"), _SOURCE_KIND, key)):
            _tampered(entry)
            return None
        return lib, source.decode(), meta, library
    except (OSError, ValueError, KeyError, TypeError, UnicodeDecodeError, CacheError):
        return None


def store_library_entry(key, source, built_library, info, root=None):
    """Move a freshly built library into the cache; returns its cached path.

    Raises OSError (or CacheError) if the entry cannot be written.
    """
    entry = _folder(root, "compiled", key)
    data = Path(built_library).read_bytes()
    sha = hashlib.sha256(data).hexdigest()
    name = f"model-{sha[:16]}.so"
    src = source.encode()
    _atomic_write(entry / "model.c", src)
    _atomic_write(entry / name, data)
    meta = dict(info, key=key, format=CACHE_FORMAT, library=name, library_sha256=sha,
                library_hmac=library_tag(data, key),
                source_hmac=sign_entry(src, _SOURCE_KIND, key))
    _atomic_write(entry / "meta.json", json.dumps(meta, indent=1, sort_keys=True).encode())
    for old in entry.glob("model-*.so"):
        if old.name != name:
            try:
                old.unlink()
            except OSError:
                pass
    return entry / name


def library_tag(image, key):
    """The tag :func:`store_library_entry` signs the library ``image`` with
    under ``key`` (what identifies a library in this process, as
    ``meta["library_hmac"]`` does for one loaded from the cache)."""
    return sign_entry(image, _LIBRARY_KIND, key)


def _entry_paths(key_parts, root, folder="equations"):
    from ..version import __version__
    key = digest("equations", CACHE_FORMAT, __version__, tuple(key_parts))
    where = _folder(root, folder)
    return key, where, where / f"{key}.pickle", where / f"{key}.json"


def load_entry(key_parts, root=None, folder="equations"):
    """The value stored under ``key_parts`` (by :func:`store_entry` or
    :func:`cached_model`), if there is a valid entry.

    The pickle is read and its HMAC tag checked (:mod:`bondgraph.cache.trust`:
    the tag covers ``folder``, the key and the bytes) before it is unpickled;
    a missing or unreadable entry is a miss, and a torn or tampered one, or
    one copied from another key's slot or another folder, is a miss with one
    :class:`CacheWarning`.

    Parameters
    ----------
    key_parts : tuple
        Everything the value depends on (the library version is added).
    root : path, optional
        Cache root; default :func:`cache_dir`.
    folder : str
        The folder of the cache root the entry is in.

    Returns
    -------
    (bool, object)
        ``(True, value)`` on a hit, ``(False, None)`` otherwise.
    """
    try:
        key, _, blob, meta_path = _entry_paths(key_parts, root, folder)
    except (OSError, CacheError) as exc:
        warn_once(f"cannot use the model cache ({exc}); set BONDGRAPH_CACHE_DIR to a "
                  f"directory only you can write")
        return False, None
    try:
        meta = _read_meta(meta_path)
        ok = isinstance(meta, dict) and meta.get("format") == CACHE_FORMAT
        data = read_trusted(blob) if ok else None
        if data is not None and meta.get("key") != key:
            _misfiled(blob, meta.get("key"))
        elif data is not None:
            if verify_entry(data, meta.get("hmac"), _pickle_kind(folder), key):
                return True, pickle.loads(data)
            _tampered(blob)
    except (OSError, ValueError, KeyError, TypeError, pickle.UnpicklingError, EOFError,
            AttributeError, ImportError):
        pass  # missing or unusable: a miss
    return False, None


def store_entry(key_parts, value, root=None, folder="equations"):
    """Pickle ``value`` and store it, signed, under ``key_parts``.

    Written completely or not at all (the pickle first, then its metadata
    with the HMAC tag, each moved into place); a value that cannot be pickled
    or a cache that cannot be written gives one :class:`CacheWarning` and
    stores nothing.

    Parameters
    ----------
    key_parts : tuple
        As for :func:`load_entry`.
    value : object
        Picklable.
    root : path, optional
        Cache root; default :func:`cache_dir`.
    folder : str
        As for :func:`load_entry`.

    Returns
    -------
    bool
        Whether the entry was written.
    """
    try:
        key, where, blob, meta_path = _entry_paths(key_parts, root, folder)
    except (OSError, CacheError) as exc:
        warn_once(f"cannot use the model cache ({exc}); set BONDGRAPH_CACHE_DIR to a "
                  f"directory only you can write")
        return False
    try:
        data = _dumps(value)
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        warn_once(f"a {type(value).__name__} cannot be pickled ({exc}); it is not cached")
        return False
    try:
        _atomic_write(blob, data)
        _atomic_write(meta_path, json.dumps({
            "key": key, "format": CACHE_FORMAT,
            "hmac": sign_entry(data, _pickle_kind(folder), key)}).encode())
    except OSError as exc:
        warn_once(f"cannot write the model cache at {where} ({exc}); set "
                  f"BONDGRAPH_CACHE_DIR to a writable directory")
        return False
    return True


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
    if not use_cache:
        cached_model.last_hit = False
        return build_fn()
    hit, value = load_entry(key_parts, root)
    if not hit:
        try:
            key = _entry_paths(key_parts, root)[0]
        except (OSError, CacheError):
            key = None
        with building(key, root) if key else contextlib.nullcontext():
            # Another process may have built it while this one waited.
            hit, value = load_entry(key_parts, root)
            if not hit:
                value = build_fn()
                store_entry(key_parts, value, root)
    cached_model.last_hit = hit
    return value


cached_model.last_hit = False


def _unevaluated(cls, args):
    return cls(*args, evaluate=False)


class _Pickler(pickle.Pickler):
    """Pickles ``Max``/``Min`` so that they are rebuilt unevaluated: their
    constructors search the arguments for redundancies (factor_terms, zero
    tests), which was 70 % of a warm start of the drill string (32 contact laws)."""

    def reducer_override(self, obj):
        sympy = sys.modules.get("sympy")        # no SymPy objects without SymPy
        if sympy is not None and isinstance(obj, (sympy.Max, sympy.Min)):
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
