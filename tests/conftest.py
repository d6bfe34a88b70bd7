"""Every test builds into one private model cache (shared by the session, so a
model compiled by one test is reused by the next), never the user's, signed
with a key of the session's. Session
scope: module-scoped fixtures that build models run after it."""

import os

import pytest


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory):
    root = tmp_path_factory.getbasetemp() / "bondgraph-cache"
    # The key that signs cache entries: private to the session too.
    settings = {"BONDGRAPH_CACHE_DIR": str(root),
                "BONDGRAPH_CACHE_KEY": str(tmp_path_factory.getbasetemp() / "cache.key")}
    old = {k: os.environ.get(k) for k in settings}
    os.environ.update(settings)
    yield root
    for k, v in old.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v
