"""Suite-wide hooks: the background jobs of ``tests/background.py``.

The modules that collect background results run last, so that by the time
they ask, the jobs have had the whole suite's time on the second core.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import background  # noqa: E402


def _module(item):
    return os.path.basename(str(item.fspath))


def pytest_collection_modifyitems(session, config, items):
    late = background.modules()
    items.sort(key=lambda item: _module(item) in late)      # stable: order kept otherwise


def pytest_collection_finish(session):
    """Queue the background jobs (docs, notebooks, example scripts) of the
    collected test modules; importing those modules registered them."""
    background.start_for([_module(item) for item in session.items])


def pytest_sessionfinish(session):
    background.stop_all()
