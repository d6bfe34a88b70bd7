import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    """Every test builds into one private cache (shared by the session), never the user's."""
    root = tmp_path_factory.getbasetemp() / "bondgraph-cache"
    monkeypatch.setenv("BONDGRAPH_CACHE_DIR", str(root))
