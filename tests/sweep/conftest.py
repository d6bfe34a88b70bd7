"""Shared set-up of the parameter-study tests: the small models the studies run
on. The private, signed model cache of the session (tests/conftest.py) is set
before any worker process or Dask cluster starts, so they inherit it."""

import os
import sys


sys.path.insert(0, os.path.dirname(__file__))


