"""Shared set-up of the parameter-study tests: a private model cache for the
whole session (set before any worker process or Dask cluster starts, so they
inherit it), and the small models the studies run on."""

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory):
    root = tmp_path_factory.getbasetemp() / "bondgraph-cache"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("BONDGRAPH_CACHE_DIR", str(root))
        yield root
