"""Slow, self-contained checks run as subprocesses on the machine's second core.

The docs build, the notebooks and the example scripts need nothing from the
test process. A test module registers them with :func:`job` when it is
imported (at collection); when collection ends, ``tests/conftest.py`` queues
the jobs of the collected modules, and one worker thread runs them one after
the other while the suite runs; the tests then collect the results with
:func:`result` (which runs a job in place if it was never queued).
"""

import os
import queue
import subprocess
import sys
import tempfile
import threading

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_JOBS = {}          # name -> (module basename, argv, env, cwd, timeout)
_DONE = {}          # name -> (returncode, stdout, stderr)
_EVENTS = {}        # name -> threading.Event, set when done
_QUEUE = queue.Queue()
_LOCK = threading.Lock()
_TMP = tempfile.mkdtemp(prefix="bondgraph-background-")
_worker = None
#: The model cache the jobs share (see _run).
SHARED_CACHE = {"BONDGRAPH_CACHE_DIR": os.path.join(_TMP, "cache"),
                "BONDGRAPH_CACHE_KEY": os.path.join(_TMP, "cache.key")}
_current = []       # the running Popen, so that stop_all can end it


def scratch(name):
    """A private folder for job ``name`` (under one temporary folder)."""
    path = os.path.join(_TMP, name.replace(os.sep, "_"))
    os.makedirs(path, exist_ok=True)
    return path


def job(name, module, argv, env=None, cwd=None, timeout=900):
    """Register job ``name`` (``python argv...``), run for the tests of ``module``
    (a test file's base name)."""
    env = {k: v for k, v in (env or {}).items() if k not in SHARED_CACHE}
    _JOBS[name] = (module, list(argv), env, cwd, timeout)


def share_session_cache():
    """Let the jobs use the session's model cache (and key) from now on: under
    pytest-xdist a job runs in place, when its result is asked for, and by
    then the session's tests have built most of what it loads (a warm
    cache, as a user's)."""
    for k in SHARED_CACHE:
        if os.environ.get(k):
            SHARED_CACHE[k] = os.environ[k]


def _run(name):
    _, argv, env, cwd, timeout = _JOBS[name]
    # One model cache and signing key for every job (they run one after the
    # other): a model one job built is warm for the next, as on a user's
    # machine; none of them is the suite's or the user's.
    full = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
                MPLBACKEND="Agg", **{**SHARED_CACHE, **env})
    try:
        proc = subprocess.Popen([sys.executable, *argv], cwd=cwd or ROOT, env=full,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        _current.append(proc)
        try:
            out, err = proc.communicate(timeout=timeout)
            res = (proc.returncode, out, err)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
            res = (-9, out, f"timed out after {timeout} s\n{err}")
        finally:
            _current.remove(proc)
    except OSError as exc:
        res = (-1, "", str(exc))
    with _LOCK:
        _DONE[name] = res
        _EVENTS[name].set()


def _work():
    while True:
        name = _QUEUE.get()
        if name is None:
            return
        _run(name)


def modules():
    """The test modules that have registered jobs."""
    return {module for module, *_rest in _JOBS.values()}


def start_for(modules):
    """Queue the registered jobs of the test modules in ``modules`` (in the
    order the modules come, which is the order their results are needed)."""
    global _worker
    order = {m: k for k, m in reversed(list(enumerate(modules)))}
    names = sorted((n for n, (m, *_r) in _JOBS.items() if m in order),
                   key=lambda n: order[_JOBS[n][0]])
    for name in names:
        with _LOCK:
            if name in _EVENTS:
                continue
            _EVENTS[name] = threading.Event()
        _QUEUE.put(name)
    if _worker is None and not _QUEUE.empty():
        _worker = threading.Thread(target=_work, name="background-jobs", daemon=True)
        _worker.start()


def result(name):
    """``(returncode, stdout, stderr)`` of job ``name``, waiting for it."""
    with _LOCK:
        queued = name in _EVENTS
        if not queued:
            _EVENTS[name] = threading.Event()
    if not queued:
        _run(name)
    _EVENTS[name].wait()
    return _DONE[name]


def stop_all():
    """End the running job and drop the queued ones (at the end of the session)."""
    while not _QUEUE.empty():
        try:
            _QUEUE.get_nowait()
        except queue.Empty:
            break
    _QUEUE.put(None)
    for proc in list(_current):
        proc.kill()
