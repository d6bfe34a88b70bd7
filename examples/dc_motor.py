"""DC motor: an electrical and a mechanical 1-junction coupled by a gyrator.

::

    Se:V ⇀ 1:i ⇀ GY:k ⇀ 1:w ⇀ I:J        (rotor inertia)
              ⇀ R:Ra        ⇀ R:b        (bearing friction)
              ⇀ I:La

A voltage step spins the rotor up to ``w = k V / (k² + Ra b)``. Writes
``motor.svg``, ``states.csv`` and ``speed.png`` into ``out/dc_motor/``.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import first_paragraph, output_dir  # noqa: E402

from bondgraph import assign_causality, derive_equations  # noqa: E402
from bondgraph.drawing import draw  # noqa: E402
from bondgraph.plotting import plot  # noqa: E402
from bondgraph.results import to_csv  # noqa: E402
from bondgraph.simulate import simulate  # noqa: E402
from bondgraph_models.demo import dc_motor  # noqa: E402

V, RA, LA, K, J, B = 12.0, 1.0, 0.5, 0.05, 0.01, 0.001


def build():
    return dc_motor(V=V, Ra=RA, La=LA, k=K, J=J, b=B)


def main(argv=None):
    out = output_dir("dc_motor", first_paragraph(__doc__), argv)
    bg = build()
    print(assign_causality(bg).report())
    eqs = derive_equations(bg)
    print(eqs)
    res = simulate(eqs, (0.0, 20.0), t_eval=np.linspace(0.0, 20.0, 801))
    steady = K * V / (K ** 2 + RA * B)
    print(f"final speed {res['omega'][-1]:.3f} rad/s (steady state {steady:.3f})")
    draw(bg, os.path.join(out, "motor.svg"))
    to_csv(res, os.path.join(out, "states.csv"), names=["p_La", "p_J", "omega", "current"])
    plot(res, ["omega", "current"], units={"omega": "rad/s", "current": "A"},
         title="DC motor, voltage step", path=os.path.join(out, "speed.png"))
    print(f"results in {out}")


if __name__ == "__main__":
    main()
