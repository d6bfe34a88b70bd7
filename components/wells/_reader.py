"""Reading a well file's fields: the YAML with the line of every field, and
the checks that name a field by its path (``string[2].od``) and its line."""

from __future__ import annotations

import math
import os

from bondgraph.checks import is_integer, is_number
from bondgraph.exceptions import ParameterError
from bondgraph.hints import did_you_mean

from .units import UnitProblem, to_internal

__all__ = ["WellFileError", "Reader", "load_yaml", "dotted"]

_NONE = object()


class WellFileError(ParameterError):
    """A well file (or a well's dict) that cannot be read as a well.

    The message starts with ``file:line: field:`` where they are known; the
    parts are kept as attributes.

    Attributes
    ----------
    source : str or None
        The well file.
    field : str or None
        The field's path (``string[2].od``).
    line : int or None
        Its line in the file (1-based).
    """

    def __init__(self, message, source=None, field=None, line=None):
        self.source, self.field, self.line = source, field, line
        self.problem = message
        where = ":".join(str(p) for p in (source, line) if p is not None)
        head = ": ".join(p for p in (where, field) if p)
        super().__init__(f"{head}: {message}" if head else message)


def dotted(path) -> str:
    """``("string", 2, "od")`` -> ``"string[2].od"``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def load_yaml(path):
    """The data of the YAML file ``path`` and the line of each field path.

    Returns
    -------
    data : object
        What ``yaml.safe_load`` gives.
    lines : dict
        Field path (tuple of keys and indices) -> line (1-based).

    Raises
    ------
    WellFileError
        An unreadable file, invalid YAML, several documents or a key given
        twice in one mapping (YAML would keep the last without a word).
    """
    import yaml
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise WellFileError(f"cannot read the well file: {exc}", source=str(path)) from None
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        lines = {(): 1}
        if node is not None:
            _walk(node, (), lines, str(path))
        data = None if node is None else loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        raise WellFileError(f"not valid YAML: {exc.problem or exc.context}",
                            source=str(path),
                            line=None if mark is None else mark.line + 1) from None
    except yaml.YAMLError as exc:
        raise WellFileError(f"not valid YAML: {exc}", source=str(path)) from None
    finally:
        loader.dispose()
    return data, lines


def _walk(node, path, lines, source):
    import yaml
    if isinstance(node, yaml.MappingNode):
        seen = {}
        for key, value in node.value:
            k = key.value if isinstance(key, yaml.ScalarNode) else str(key.value)
            line = key.start_mark.line + 1
            if k in seen:
                raise WellFileError(f"key {k!r} given twice in one mapping (first on line "
                                    f"{seen[k]}); expected each key once", source=source,
                                    field=dotted(path + (k,)), line=line)
            seen[k] = line
            lines[path + (k,)] = line
            _walk(value, path + (k,), lines, source)
    elif isinstance(node, yaml.SequenceNode):
        for i, value in enumerate(node.value):
            lines[path + (i,)] = value.start_mark.line + 1
            _walk(value, path + (i,), lines, source)


class Reader:
    """Typed access to a well's fields, each refusal naming the field, its
    line and what was expected.

    Parameters
    ----------
    source : str or None
        The well file (named in the messages).
    lines : dict or None
        Field path -> line (from :func:`load_yaml`).
    base_dir : str
        The folder relative file names are read from.
    """

    def __init__(self, source=None, lines=None, base_dir="."):
        self.source, self.lines, self.base_dir = source, dict(lines or {}), base_dir

    def line(self, path):
        """The line of ``path``, or of its nearest ancestor with one."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get(())

    def error(self, path, message) -> WellFileError:
        """The error naming ``path`` (not raised)."""
        return WellFileError(message, source=self.source, field=dotted(path) or None,
                             line=self.line(path))

    def mapping(self, data, path, allowed, required=()):
        """``data`` checked to be a mapping of the ``allowed`` keys, with the
        ``required`` ones (a dict)."""
        what = dotted(path) or "the well"
        if not isinstance(data, dict):
            raise self.error(path, f"{_show(data)} is not a mapping; expected {what} as "
                                   f"keys {', '.join(allowed)}")
        for key in data:
            if key not in allowed:
                raise self.error(tuple(path) + (key,),
                                 f"unknown key {key!r}{did_you_mean(str(key), allowed)}; "
                                 f"expected one of {', '.join(allowed)}")
        for key in required:
            if key not in data:
                raise self.error(path, f"missing key {key!r}; expected {what} with "
                                       f"{', '.join(required)}")
        return data

    def sequence(self, data, path, what, empty=False):
        """``data`` checked to be a list (non-empty unless ``empty``)."""
        if not isinstance(data, list) or (not data and not empty):
            raise self.error(path, f"{_show(data)}; expected {what}")
        return data

    def quantity(self, data, path, key, kind, default=_NONE, sign=None):
        """``data[key]`` as a number in ``kind``'s unit (see :mod:`.units`).

        Parameters
        ----------
        sign : {None, ">0", ">=0"}
            What the value must be.
        default : optional
            Returned when ``key`` is absent (required when no default).
        """
        p = tuple(path) + (key,)
        present = key < len(data) if isinstance(data, list) else key in data
        if not present or data[key] is None:
            if default is _NONE:
                raise self.error(p if present else path,
                                 f"no value; expected {_expected(kind)}" if present else
                                 f"missing key {key!r}")
            return default
        try:
            v = to_internal(data[key], kind)
        except UnitProblem as exc:
            raise self.error(p, str(exc)) from None
        if sign == ">0" and not v > 0 or sign == ">=0" and not v >= 0:
            raise self.error(p, f"{_show(data[key])} is {'negative' if v < 0 else 'zero'};"
                                f" expected {_expected(kind)} {sign[:-1]} {sign[-1]}")
        return v

    def number(self, data, path, key, default=_NONE, sign=None):
        """A plain number (dimensionless: a friction factor, a ratio)."""
        return self.quantity(data, path, key, "dimensionless", default, sign)

    def text(self, data, path, key, default=_NONE, choices=None):
        """A string (one of ``choices`` when given)."""
        p = tuple(path) + (key,)
        if key not in data:
            if default is _NONE:
                raise self.error(path, f"missing key {key!r}")
            return default
        v = data[key]
        if not isinstance(v, str) or not v.strip():
            raise self.error(p, f"{_show(v)} is not a name; expected "
                                + (f"one of {', '.join(choices)}" if choices else "a string"))
        if choices is not None and v not in choices:
            raise self.error(p, f"{v!r}{did_you_mean(v, choices)}; expected one of "
                                f"{', '.join(choices)}")
        return v

    def flag(self, data, path, key, default=False):
        """A true/false value."""
        v = data.get(key, default)
        if not isinstance(v, bool):
            raise self.error(tuple(path) + (key,), f"{_show(v)}; expected true or false")
        return v

    def count(self, data, path, key):
        """A whole number > 0."""
        v = data[key]
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if not is_integer(v) or v <= 0:
            raise self.error(tuple(path) + (key,), f"{_show(v)}; expected a whole number > 0")
        return int(v)

    def file(self, data, path, key):
        """A file name, relative to the well file's folder; it must exist."""
        name = self.text(data, path, key)
        full = name if os.path.isabs(name) else os.path.join(self.base_dir, name)
        if not os.path.isfile(full):
            raise self.error(tuple(path) + (key,), f"{name!r}: no such file "
                                                   f"({full}); expected a file name "
                                                   f"relative to the well file")
        return full


def _expected(kind):
    from .units import KINDS
    return KINDS[kind][1].split(",")[0]


def _show(v):
    if is_number(v) and not math.isfinite(float(v)):
        return f"{v!r} (not finite)"
    return repr(v)
