"""The hostile-input suite: every test gets a private cache and key, and the
cache-trust module forgets what earlier tests taught it (warnings given, keys
read, the private fallback directory)."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    from bondgraph.numeric import cache_trust
    monkeypatch.setenv("BONDGRAPH_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("BONDGRAPH_CACHE_KEY", str(tmp_path / "config" / "cache.key"))
    monkeypatch.setattr(cache_trust, "_KEYS", {})
    monkeypatch.setattr(cache_trust, "_WARNED", set())
    monkeypatch.setattr(cache_trust, "_PRIVATE", [])
    return tmp_path / "cache"


def python(code, *args, **kw):
    """Start ``python -c code`` with the project on the path (a Popen)."""
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
               MPLBACKEND="Agg")
    env.update(kw.pop("env", {}))
    return subprocess.Popen([sys.executable, "-c", code, *args], env=env, cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
