"""Every test builds into one private model cache (shared by the session, so a
model compiled by one test is reused by the next), never the user's. Session
scope: module-scoped fixtures that build models run after it."""

import os

import pytest


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory):
    root = tmp_path_factory.getbasetemp() / "bondgraph-cache"
    old = os.environ.get("BONDGRAPH_CACHE_DIR")
    os.environ["BONDGRAPH_CACHE_DIR"] = str(root)
    yield root
    if old is None:
        os.environ.pop("BONDGRAPH_CACHE_DIR", None)
    else:
        os.environ["BONDGRAPH_CACHE_DIR"] = old
