"""Metric functions of the parameter-study tests (module level, so that worker
processes receive them by reference)."""

import os
import time

CALLS = {"count": 0}


def counted_final(result):
    """The final deflection, counting the calls made in this process."""
    CALLS["count"] += 1
    return float(result["q_spring"][-1])


def logged_final(result):
    """The final deflection, after a pause, appending the point's damping to the
    file named by $SWEEP_TEST_LOG (so a test can tell which points ran)."""
    time.sleep(0.01)
    damping = result.parameters[result.model.parameter_names.index("R_damper")]
    with open(os.environ["SWEEP_TEST_LOG"], "a") as fh:
        fh.write(f"{float(damping)!r}\n")
    return float(result["q_spring"][-1])


def fails_above(result, case):
    """Raises for strong damping: a metric that fails on some points."""
    damping = result.parameters[result.model.parameter_names.index("R_damper")]
    if damping > 1.0:
        raise RuntimeError(f"refusing damping {damping}")
    return float(result["q_spring"][-1])
