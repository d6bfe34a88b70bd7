"""The start-up of each top-drive controller, from rest on bottom and with the
standard operating sequence (note D8 of docs/physics.md, the start-up table).

For each controller (the three of the drilling option ``controller`` and the
two tuned for the stability margin, :func:`bondgraph_models.tuning.tune_for_margin`)
and set-point, two 150 s runs of the default well with the velocity-weakening
bit, through :func:`bondgraph_models.drilling.run` (what ``bondgraph run
drilling`` does):

* *rest*: on bottom from rest, the bit stuck under its weight: the severity
  over the whole cycles of the last 75 s and when the bit first turned;
* *spin-up*: ``Schedule.spin_up_then_tag(rpm, 97.3 kN, t_spin=20, ramp=20,
  off_bottom=0.01)``: the set-point ramped 0 -> rpm over 10 s off bottom, the
  weight ramped on from 20 s (tagged at 21.2 s): the last phase's statistics
  (95-150 s), the stall and break-free after the first weight on bit, and the
  summary's verdict (steady, stick-slip limit cycle, never broke free, ...).

    python benchmarks/startup_table.py [--rpm 35,40,60,80] [--full]

``--full`` keeps the four lateral modes each way (the command line's model);
by default they are left out (``n_x = n_y = 0``: the same numbers, note D7).
"""

import argparse
import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from bondgraph_models import drilling  # noqa: E402
from bondgraph_models.drilling.schedule import Schedule  # noqa: E402
from bondgraph_models.tuning import tune_for_margin  # noqa: E402

WOB = 97347.0


def cell_rest(s):
    b = s["bit_speed"]
    free = b.get("breakaway_time")
    return (f"{b['stick_slip_severity']:.2g}" + (f" ({100 * b['stick_time_fraction']:.0f} % "
                                                 f"stuck)" if b["stick_time_fraction"] else "")
            + (f", free at {free:.1f} s" if free is not None else ", never free"))


def cell_spin(s):
    q = s["sequence"]
    e, last = q["events"], q["phases"][-1]["statistics"]
    if e["never_broke_free"]:
        start = f"stalled at {e['stalled_at']:.1f} s, never free"
    elif e["stalled_at"] is not None:
        start = f"stall {e['stalled_at']:.1f} → free {e['broke_free_at']:.1f} s"
    else:
        start = "no stall"
    return f"{last['stick_slip_severity']:.2g}, {start}; {q['verdict']}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rpm", default="35,40,60,80", help="set-points [rev/min]")
    parser.add_argument("--full", action="store_true", help="with the lateral modes")
    args = parser.parse_args(argv)
    rpms = [float(r) for r in args.rpm.split(",")]
    lateral = {} if args.full else dict(n_x=0, n_y=0)
    controllers = {"stiff PI": "pi", "SoftTorque": "softtorque",
                   "SoftTorque, tuned": tune_for_margin("softtorque").controller,
                   "impedance matching": "impedance",
                   "impedance, tuned": tune_for_margin("impedance").controller}
    print("| controller | rpm | rest: severity, breakaway | spin-up: severity (95-150 s), "
          "stall -> break-free; verdict |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as out:
        for label, c in controllers.items():
            for rpm in rpms:
                rest = drilling.run(out, t_end=150.0, rpm=rpm, controller=c, **lateral)
                spin = drilling.run(out, t_end=150.0, rpm=rpm, controller=c, **lateral,
                                    schedule=Schedule.spin_up_then_tag(
                                        rpm=rpm, wob=WOB, t_spin=20.0, ramp=20.0,
                                        off_bottom=0.01))
                print(f"| {label} | {rpm:g} | {cell_rest(rest)} | {cell_spin(spin)} |",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
