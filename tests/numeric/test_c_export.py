"""The exported C compiles standalone with -Wall -Werror and computes the same
right-hand side as Python."""

import ctypes
import subprocess

import numpy as np
import pytest

from bondgraph.export.c import to_c
from bondgraph.numeric import compiled as compiled_mod
from bondgraph.numeric import numeric_model
from numeric_models import MODELS, cart_pendulum

CC = compiled_mod.find_compiler()
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def _run(args, cwd):
    proc = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


@pytest.mark.parametrize("name", sorted(MODELS))
def test_compiles_standalone_with_warnings_as_errors(name, tmp_path):
    src, hdr = to_c(MODELS[name](), prefix="m")
    (tmp_path / "m.c").write_text(src)
    (tmp_path / "m.h").write_text(hdr)
    _run([CC, "-std=c99", "-c", "-Wall", "-Wextra", "-Werror", "-pedantic", "m.c"], tmp_path)
    # the header agrees with the source (a conflicting prototype is an error)
    (tmp_path / "both.c").write_text('#include "m.h"\n#include "m.c"\n')
    _run([CC, "-std=c99", "-c", "-Wall", "-Werror", "both.c"], tmp_path)


def test_standalone_program_gives_the_python_rhs(tmp_path):
    eqs = cart_pendulum()
    src, hdr = to_c(eqs)                     # prefix: the model's name, "cart"
    assert "q_cart.theta" in src and "[0] F" in hdr
    (tmp_path / "cart.c").write_text(src)
    (tmp_path / "cart.h").write_text(hdr)
    (tmp_path / "main.c").write_text(r'''
#include <stdio.h>
#include "cart.h"
int main(void) {
    double x[CART_NX] = {0.1, 0.7, 0.3, -0.2}, u[CART_NU] = {0.4}, p[CART_NP] = {0.25};
    double dx[CART_NX];
    if (cart_rhs(0.5, x, u, p, NULL, dx)) return 1;
    for (int i = 0; i < CART_NX; ++i) printf("%.17g\n", dx[i]);
    return 0;
}
''')
    _run([CC, "-std=c99", "-Wall", "-Werror", "-o", "prog", "main.c", "cart.c", "-lm"],
         tmp_path)
    out = np.array([float(s) for s in _run([str(tmp_path / "prog")], tmp_path).split()])
    ref = numeric_model(eqs).rhs(0.5, np.array([0.1, 0.7, 0.3, -0.2]), np.array([0.4]),
                                 np.array([0.25]))
    np.testing.assert_allclose(out, ref, rtol=1e-13)


def test_shared_library_via_ctypes(tmp_path):
    eqs = MODELS["nlloop"]()
    src, _ = to_c(eqs, prefix="nl")
    (tmp_path / "nl.c").write_text(src)
    _run([CC, "-std=c99", "-O2", "-shared", "-fPIC", "-o", "nl.so", "nl.c", "-lm"], tmp_path)
    lib = ctypes.CDLL(str(tmp_path / "nl.so"))
    x, u, p = np.array([0.3]), np.array([1.0]), np.array([2.0, 0.5])
    z, dx = np.zeros(len(eqs.algebraic)), np.empty(1)
    vp = ctypes.c_void_p
    lib.nl_rhs.argtypes = [ctypes.c_double, vp, vp, vp, vp, vp]
    assert lib.nl_rhs(0.0, x.ctypes.data, u.ctypes.data, p.ctypes.data, z.ctypes.data,
                      dx.ctypes.data) == 0
    np.testing.assert_allclose(dx, numeric_model(eqs).rhs(0.0, x, u, p), rtol=1e-12)
    sizes = (ctypes.c_int * 5)()
    lib.nl_sizes(sizes)
    assert list(sizes) == [1, 1, 2, 0, 1]   # the loop is torn at one variable
