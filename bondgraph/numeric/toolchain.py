"""The C toolchain of the compiled backend: finding the compiler, naming it for
the cache key, and compiling a shared library (the model's code and the
integration loops as two translation units, compiled in parallel).

Standard library only: no NumPy, no SymPy.
"""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..exceptions import BondGraphError

__all__ = ["DEFAULT_CFLAGS", "CompilerWarning", "find_compiler", "compile_shared"]

#: Flags of every build. No -ffast-math: it would break IEEE semantics that the
#: agreement with the numpy backend (1e-12) and NaN detection rely on.
DEFAULT_CFLAGS = ("-O2", "-shared", "-fPIC", "-std=c99")


class CompilerWarning(UserWarning):
    """No C compiler was found; the numpy backend is used instead."""


def find_compiler():
    """Path of the C compiler, or None (``$BONDGRAPH_CC``, ``$CC``, cc, gcc, clang)."""
    for env in ("BONDGRAPH_CC", "CC"):
        if os.environ.get(env):
            found = shutil.which(os.environ[env])
            if found:
                return found
    for name in ("cc", "gcc", "clang"):
        found = shutil.which(name)
        if found:
            return found
    return None


_COMPILER_IDS = {}


def _compiler_id(cc):
    if cc not in _COMPILER_IDS:
        try:
            out = subprocess.run([cc, "--version"], capture_output=True, text=True,
                                 timeout=30).stdout
            _COMPILER_IDS[cc] = f"{cc}|{out.splitlines()[0] if out else ''}"
        except (OSError, subprocess.SubprocessError):
            _COMPILER_IDS[cc] = cc
    return _COMPILER_IDS[cc]


class _CompilerRun:
    """One compiler process, started at once and waited for later."""

    def __init__(self, cc, args, source=None, src_path=None):
        if source is not None:
            Path(src_path).write_text(source)
        self.cc = cc
        self.proc = subprocess.Popen([cc, *args], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)

    def wait(self):
        _, err = self.proc.communicate()
        if self.proc.returncode != 0:
            raise BondGraphError(f"compiling the generated C code failed ({self.cc}):\n"
                                 f"{err[-4000:]}")

    def cancel(self):
        """Stop the compiler if it still runs (the other unit failed)."""
        if self.proc.returncode is None:
            self.proc.kill()
            self.proc.communicate()


def compile_shared(source, out_path, cc=None, cflags=DEFAULT_CFLAGS, loops=None,
                   loops_object=None, keep_loops_object=None):
    """Compile C ``source`` to the shared library ``out_path``.

    ``source`` may be a callable that returns it. With ``loops`` (the source of
    a second translation unit: the integration loops, which need only the
    prototypes of the model's functions), that unit is compiled first and in
    a process of its own, while ``source()`` is generated and compiled, and
    its object is handed to ``keep_loops_object`` (bytes); or, given as
    ``loops_object`` (the bytes of an earlier compilation with the same
    compiler and flags), it is only linked.
    """
    cc = cc or find_compiler()
    if cc is None:
        raise BondGraphError("no C compiler found; install one (e.g. gcc) or set $CC")
    with tempfile.TemporaryDirectory(prefix="bondgraph-cc-") as tmp:
        tmp = Path(tmp)
        tmp_out = tmp / "model.so"
        if loops is None:
            text = source() if callable(source) else source
            _CompilerRun(cc, [*cflags, "-o", str(tmp_out), str(tmp / "model.c"), "-lm"],
                         text, tmp / "model.c").wait()
        else:
            objects = [cflag for cflag in cflags if cflag != "-shared"] + ["-c"]
            first = None
            if loops_object is not None:
                (tmp / "loops.o").write_bytes(loops_object)
            else:
                first = _CompilerRun(cc, [*objects, "-o", str(tmp / "loops.o"),
                                          str(tmp / "loops.c")], loops, tmp / "loops.c")
            try:
                text = source() if callable(source) else source
                _CompilerRun(cc, [*objects, "-o", str(tmp / "model.o"), str(tmp / "model.c")],
                             text, tmp / "model.c").wait()
                if first is not None:
                    first.wait()
            finally:
                if first is not None:
                    first.cancel()
            _CompilerRun(cc, [*cflags, "-o", str(tmp_out), str(tmp / "model.o"),
                              str(tmp / "loops.o"), "-lm"]).wait()
            if first is not None and keep_loops_object is not None:
                keep_loops_object((tmp / "loops.o").read_bytes())
        shutil.move(str(tmp_out), str(out_path))
    return out_path
