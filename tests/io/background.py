"""Slow, self-contained checks (the docs build, the notebooks) started as
subprocesses as soon as collection ends, so that they run on the second core
while the rest of the suite runs; their tests collect the results.

A job is registered with :func:`job` (its command line, environment and
working directory); :func:`start_for` starts the jobs whose test modules were
collected; :func:`result` waits for one (starting it if nobody did).
"""

import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
_JOBS = {}          # name -> (module basename, argv, env, cwd)
_RUNNING = {}       # name -> Popen
_DONE = {}          # name -> (returncode, stdout, stderr)
_TMP = tempfile.mkdtemp(prefix="bondgraph-background-")


def scratch(name):
    """A private folder for job ``name`` (removed by the OS's temp clean-up)."""
    path = os.path.join(_TMP, name)
    os.makedirs(path, exist_ok=True)
    return path


def job(name, module, argv, env=None, cwd=None):
    """Register a job run by the tests of ``module`` (a file name)."""
    _JOBS[name] = (module, argv, env, cwd)


def _start(name):
    _, argv, env, cwd = _JOBS[name]
    full = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
                MPLBACKEND="Agg", **(env or {}))
    _RUNNING[name] = subprocess.Popen([sys.executable, *argv], cwd=cwd or ROOT, env=full,
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def start_for(modules):
    """Start every registered job whose test module is in ``modules``."""
    for name, (module, *_rest) in _JOBS.items():
        if module in modules and name not in _RUNNING and name not in _DONE:
            _start(name)


def result(name, timeout=900):
    """``(returncode, stdout, stderr)`` of job ``name``."""
    if name not in _DONE:
        if name not in _RUNNING:
            _start(name)
        proc = _RUNNING.pop(name)
        out, err = proc.communicate(timeout=timeout)
        _DONE[name] = (proc.returncode, out, err)
    return _DONE[name]


def stop_all():
    """End the jobs still running (at the end of the session)."""
    for proc in _RUNNING.values():
        proc.kill()
        proc.communicate()
    _RUNNING.clear()
