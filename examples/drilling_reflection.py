"""How much of a torsional wave the top drive sends back down the string: the
reflection coefficient ``|r(w)|`` of the stiff PI, SoftTorque and impedance
matching on the default drilling well (note D7 of docs/physics.md).

Each drive with its controller is linearised about its steady state
(:func:`bondgraph_components.reflection.reflection_coefficient`); ``w0``, the
string's first torsional frequency, is marked. With ``--tuned`` the two
controllers tuned for the stability margin over 35-100 rpm
(:func:`bondgraph_models.tuning.tune_for_margin`, about 20 s) are drawn too.

Writes ``reflection.png`` and prints ``|r(w0)|`` for each.

    python examples/drilling_reflection.py [--out DIR] [--tuned]
"""

import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from bondgraph_components.controllers import tune  # noqa: E402
from bondgraph_components.reflection import plot_reflection  # noqa: E402
from bondgraph_models import drilling  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--out", default=os.path.join("out", "drilling_reflection"),
                        help="output directory (default out/drilling_reflection)")
    parser.add_argument("--tuned", action="store_true",
                        help="add the controllers tuned for the stability margin")
    args = parser.parse_args(argv)
    layout = drilling.layout_for(drilling.options._options({}))
    controllers = {"stiff PI": tune("pi", layout), "SoftTorque": tune("softtorque", layout),
                   "impedance matching": tune("impedance", layout)}
    if args.tuned:
        from bondgraph_models.tuning import tune_for_margin
        for kind, label in (("softtorque", "SoftTorque, tuned"),
                            ("impedance", "impedance, tuned")):
            controllers[label] = tune_for_margin(kind).controller
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "reflection.png")
    fig, at = plot_reflection(controllers, layout, path)
    for label, r in at.items():
        print(f"{label:>20}: |r(w0)| = {r:.3f}")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
