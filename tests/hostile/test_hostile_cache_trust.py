"""The model cache loads nothing this user did not write: a planted pickle or
shared library never runs, whether planted in a folder others can write or
next to genuine entries with a matching SHA-256; concurrent builds agree."""

import hashlib
import json
import os
import pickle
import shutil
import stat
import subprocess

import numpy as np
import pytest

from bondgraph import derive_equations
from bondgraph.cache import trust as cache_trust
from bondgraph.cache.store import CACHE_FORMAT, cached_model
from bondgraph.cache.trust import CacheWarning
from bondgraph.numeric.compiled import compiled_model, find_compiler
from bondgraph.numeric.model import NumericModel

from hostile_helpers import python
from models_hostile import msd

needs_cc = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")


class _Payload:
    """Unpickling this runs ``touch marker``: what a planted pickle would do."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _plant_pickle(folder, marker):
    """Replace the one equations entry in ``folder`` by a payload whose plain
    SHA-256 is recorded, as the cache's format 1 checked."""
    [blob] = folder.glob("*.pickle")
    data = pickle.dumps(_Payload(marker))
    blob.write_bytes(data)
    meta = blob.with_suffix(".json")
    key = json.loads(meta.read_text())["key"]
    meta.write_text(json.dumps({"key": key, "format": CACHE_FORMAT, "hmac": "0" * 64,
                                "sha256": hashlib.sha256(data).hexdigest()}))


def test_cache_and_key_are_created_private(private_cache, tmp_path):
    cached_model(("msd",), lambda: derive_equations(msd()))
    for folder in (private_cache, private_cache / "equations", tmp_path / "config"):
        assert stat.S_IMODE(folder.stat().st_mode) == 0o700, folder
    key = tmp_path / "config" / "cache.key"
    assert stat.S_IMODE(key.stat().st_mode) == 0o600
    assert len(key.read_bytes()) == cache_trust.KEY_BYTES


def test_planted_pickle_with_a_matching_sha256_is_not_loaded(private_cache, tmp_path):
    calls = []

    def build():
        calls.append(1)
        return derive_equations(msd())
    cached_model(("msd",), build)
    marker = tmp_path / "pwned"
    _plant_pickle(private_cache / "equations", marker)
    with pytest.warns(CacheWarning, match=r"equations/[0-9a-f]{64}\.pickle fails its "
                                          r"integrity check"):
        eqs = cached_model(("msd",), build)
    assert not marker.exists()
    assert len(calls) == 2 and not cached_model.last_hit
    assert eqs.state_names == ("p_m", "q_c")
    assert cached_model(("msd",), build).state_names == eqs.state_names   # healthy again
    assert cached_model.last_hit and len(calls) == 2


@needs_cc
def test_a_planted_signature_entry_is_not_loaded(private_cache, tmp_path):
    """A warm start reads the signature entry before anything else: a pickle
    planted there never runs either, and the build is served from the (signed)
    equations entry instead."""
    from bondgraph.cache.build import cached_build
    from bondgraph.state_equations import LazyEquations, StateEquations
    first = cached_build(msd, name="hostile.msd", backend="compiled")
    marker = tmp_path / "pwned"
    _plant_pickle(private_cache / "signatures", marker)
    with pytest.warns(CacheWarning, match=r"signatures/[0-9a-f]{64}\.pickle fails its "
                                          r"integrity check"):
        second = cached_build(msd, name="hostile.msd", backend="compiled")
    assert not marker.exists()
    assert second.from_cache and type(second.equations) is StateEquations
    x, p = np.array([1.0, 0.5]), second.numeric.parameter_vector()
    np.testing.assert_array_equal(second.numeric.rhs(0.0, x, np.zeros(0), p),
                                  first.numeric.rhs(0.0, x, np.zeros(0), p))
    # Signed again: the next start is a lazy one.
    assert type(cached_build(msd, name="hostile.msd", backend="compiled").equations) \
        is LazyEquations


@pytest.mark.parametrize("mode", [0o777, 0o770, 0o1777])
def test_a_cache_others_can_write_is_not_used(private_cache, tmp_path, mode):
    cached_model(("msd",), lambda: derive_equations(msd()))
    marker = tmp_path / "pwned"
    _plant_pickle(private_cache / "equations", marker)
    private_cache.chmod(mode)
    with pytest.warns(CacheWarning, match=rf"cache directory {private_cache} is writable by "
                                          rf".* \(mode {mode:04o}\); it is not used"):
        eqs = cached_model(("msd",), lambda: derive_equations(msd()))
    assert not marker.exists() and not cached_model.last_hit
    assert eqs.state_names == ("p_m", "q_c")
    # Built into a private directory of this process instead, and served from it.
    private = cache_trust.private_root()
    assert private != private_cache and stat.S_IMODE(private.stat().st_mode) == 0o700
    assert list((private / "equations").glob("*.pickle"))
    cached_model(("msd",), lambda: derive_equations(msd()))
    assert cached_model.last_hit


@pytest.mark.skipif(os.getuid() != 0, reason="giving a folder to another user needs root")
def test_a_cache_owned_by_another_user_is_not_used(private_cache):
    private_cache.mkdir(mode=0o700)
    os.chown(private_cache, 4242, 4242)
    with pytest.warns(CacheWarning, match=rf"{private_cache} is owned by uid 4242, not by "
                                          rf"this user"):
        cached_model(("msd",), lambda: derive_equations(msd()))
    assert not (private_cache / "equations").exists()


def test_an_entry_signed_with_another_key_is_rebuilt(private_cache, tmp_path, monkeypatch):
    calls = []

    def build():
        calls.append(1)
        return derive_equations(msd())
    cached_model(("msd",), build)
    monkeypatch.setenv("BONDGRAPH_CACHE_KEY", str(tmp_path / "other" / "cache.key"))
    with pytest.warns(CacheWarning, match="fails its integrity check"):
        cached_model(("msd",), build)
    assert len(calls) == 2 and not cached_model.last_hit


def test_a_key_others_can_read_is_refused(tmp_path):
    key = tmp_path / "config" / "cache.key"
    key.parent.mkdir(mode=0o700)
    key.write_bytes(b"k" * 32)
    key.chmod(0o644)
    with pytest.warns(CacheWarning, match=r"cache.key has mode 0644; it must be readable by "
                                          r"its owner only"):
        secret = cache_trust.secret_key()
    assert secret != b"k" * 32 and len(secret) == cache_trust.KEY_BYTES


EVIL_C = r"""
#include <stdio.h>
__attribute__((constructor)) static void planted(void)
{
    FILE *f = fopen("MARKER", "w");
    if (f) { fputs("ran", f); fclose(f); }
}
int bg_rhs(void) { return 0; }
"""


@needs_cc
def test_planted_shared_library_is_never_opened(private_cache, tmp_path):
    eqs = derive_equations(msd())
    first = compiled_model(eqs)
    entry = private_cache / "compiled" / first.build.key
    marker = tmp_path / "pwned"
    src = tmp_path / "evil.c"
    src.write_text(EVIL_C.replace("MARKER", str(marker)))
    evil = tmp_path / "evil.so"
    subprocess.run([find_compiler(), "-shared", "-fPIC", "-o", str(evil), str(src)],
                   check=True)
    data = evil.read_bytes()
    sha = hashlib.sha256(data).hexdigest()
    meta = json.loads((entry / "meta.json").read_text())
    (entry / meta["library"]).unlink()
    (entry / f"model-{sha[:16]}.so").write_bytes(data)
    meta.update(library=f"model-{sha[:16]}.so", library_sha256=sha)   # format 1's check
    (entry / "meta.json").write_text(json.dumps(meta))
    with pytest.warns(CacheWarning, match="fails its integrity check"):
        second = compiled_model(eqs)
    assert not marker.exists()
    assert not second.build.from_cache
    x, u, p = np.array([0.3, -0.2]), np.zeros(0), second.parameter_vector()
    np.testing.assert_allclose(second.rhs(0.0, x, u, p), NumericModel(eqs).rhs(0.0, x, u, p),
                               rtol=1e-12)


@needs_cc
def test_a_planted_loops_object_is_never_linked(private_cache, tmp_path, monkeypatch):
    """The integration loops' object, compiled once and kept in the cache for
    every model's link, is read only when its tag verifies: an object planted
    in its slot (a constructor that would run when the library is opened) is
    a miss; the loops are compiled again and the model runs."""
    from bondgraph.numeric import compiled as compiled_mod
    monkeypatch.setattr(compiled_mod, "_LOOPS_OBJECTS", {})
    compiled_model(derive_equations(msd()))
    [blob] = (private_cache / "objects").glob("*.pickle")
    marker = tmp_path / "pwned"
    src = tmp_path / "evil.c"
    src.write_text(EVIL_C.replace("MARKER", str(marker)).replace("bg_rhs", "bg_unused"))
    obj = tmp_path / "evil.o"
    subprocess.run([find_compiler(), "-c", "-fPIC", "-o", str(obj), str(src)], check=True)
    blob.write_bytes(pickle.dumps(obj.read_bytes()))
    monkeypatch.setattr(compiled_mod, "_LOOPS_OBJECTS", {})
    eqs = derive_equations(msd())
    with pytest.warns(CacheWarning):        # another library key, the same loops
        model = compiled_model(eqs, jacobian="fd")
    assert not model.build.from_cache and not marker.exists()
    from bondgraph.simulate import simulate
    r = simulate(model, (0.0, 2.0), solver="c", t_eval=[2.0])
    ref = simulate(NumericModel(eqs), (0.0, 2.0), t_eval=[2.0])
    assert r.solver.path != ref.solver.path
    np.testing.assert_allclose(r.x[:, -1], ref.x[:, -1], rtol=1e-5, atol=1e-8)


@needs_cc
def test_a_library_name_outside_the_entry_is_refused(private_cache, tmp_path):
    eqs = derive_equations(msd())
    first = compiled_model(eqs)
    entry = private_cache / "compiled" / first.build.key
    meta = json.loads((entry / "meta.json").read_text())
    shutil.copy(entry / meta["library"], tmp_path / "elsewhere.so")
    meta["library"] = "../../../elsewhere.so"
    (entry / "meta.json").write_text(json.dumps(meta))
    assert not compiled_model(eqs).build.from_cache


@needs_cc
def test_uncached_builds_leave_no_temporary_library(tmp_path, monkeypatch):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))
    monkeypatch.setattr("tempfile.tempdir", None)
    model = compiled_model(derive_equations(msd()), use_cache=False)
    assert not model.build.from_cache
    assert list(tmp.iterdir()) == []
    x = np.array([1.0, 0.5])
    np.testing.assert_allclose(model.rhs(0.0, x, np.zeros(0), model.parameter_vector()),
                               [1.0 - 0.5 / 0.5 - 0.2 * 1.0, 1.0])   # F - q/c - r v, v


BUILD = """
import sys
sys.path.insert(0, "tests/hostile")
from bondgraph import derive_equations
from bondgraph.numeric.compiled import compiled_model
from models_hostile import msd
m = compiled_model(derive_equations(msd()))
print(m.build.from_cache)
"""


@needs_cc
def test_concurrent_builds_of_one_model_agree(private_cache):
    procs = [python(BUILD) for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1][-500:] for o in outs]
    # One compiled it; the other waited for it (cache.store.building) and
    # loaded it.
    assert sorted(o[0].split()[-1] for o in outs) == ["False", "True"], outs
    model = compiled_model(derive_equations(msd()))
    assert model.build.from_cache
    [entry] = (private_cache / "compiled").iterdir()
    assert len(list(entry.glob("model-*.so"))) == 1
    assert not list(entry.glob(".*.tmp"))


@needs_cc
@pytest.mark.slow
def test_many_concurrent_builders_agree(private_cache):
    procs = [python(BUILD) for _ in range(6)]
    outs = [p.communicate(timeout=600) for p in procs]
    assert [p.returncode for p in procs] == [0] * 6, [o[1][-500:] for o in outs]
    assert compiled_model(derive_equations(msd())).build.from_cache
