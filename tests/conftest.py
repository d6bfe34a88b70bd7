"""Suite-wide fixtures and hooks.

Every test builds into one private model cache (shared by the session and
its pytest-xdist workers, so a model compiled by one test is reused by the
next), never the user's, signed with a key of the session's. Session scope: module-scoped fixtures that build
models run after it.

The background jobs of ``tests/background.py`` (docs build, notebooks,
example scripts) are queued when collection ends; the modules that collect
their results run last, so that by the time they ask, the jobs have had the
whole suite's time on the second core.
"""

import os
import sys

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run and machine (a failure
# is found again; the time of a run does not depend on the draw).
settings.register_profile("bondgraph", derandomize=True)
settings.load_profile("bondgraph")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import background  # noqa: E402


def _worker():
    """The pytest-xdist worker's name (``gw0``...), None when run in one process."""
    return os.environ.get("PYTEST_XDIST_WORKER")


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory):
    # One cache for the whole run: with pytest-xdist, the workers' base
    # folders share a parent, and a model one worker built the other loads.
    base = tmp_path_factory.getbasetemp()
    if _worker() is not None:
        base = base.parent
    root = base / "bondgraph-cache"
    # The key that signs cache entries: private to the session too.
    settings = {"BONDGRAPH_CACHE_DIR": str(root),
                "BONDGRAPH_CACHE_KEY": str(base / "cache.key")}
    old = {k: os.environ.get(k) for k in settings}
    os.environ.update(settings)
    if _worker() is not None:
        background.share_session_cache()
    yield root
    for k, v in old.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


def _module(item):
    return os.path.basename(str(item.fspath))


def pytest_collection_modifyitems(session, config, items):
    late = background.modules()
    items.sort(key=lambda item: _module(item) in late)      # stable: order kept otherwise


def pytest_collection_finish(session):
    """Queue the background jobs of the collected test modules; importing
    those modules registered them. A pytest-xdist worker collects every
    module but runs only some: there each job runs when its result is first
    asked for, in the worker that runs its module (the other core is busy
    with the other worker)."""
    if _worker() is None:
        background.start_for([_module(item) for item in session.items])


def pytest_sessionfinish(session):
    background.stop_all()
