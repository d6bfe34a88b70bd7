"""Gear train: a motor inertia, a gear pair (TF), a compliant shaft and a load.

::

    Se:T ⇀ 1:w1 ⇀ TF:n ⇀ 0:shaft ⇀ 1:w2 ⇀ I:J2
              ⇀ I:J1          ⇀ C:k         ⇀ R:b2

Torque on the motor side reaches the load multiplied by the ratio ``1/n``
(``w2_gear = n w1``); the shaft twist settles at ``T / (n k)``. Writes
``gears.svg``, ``gears.png`` (the same drawing via matplotlib),
``states.csv`` and ``states.png`` into ``out/gear_train/``.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import first_paragraph, output_dir  # noqa: E402

from bondgraph import TF, BondGraph, C, I, One, R, Se, Zero, derive_equations  # noqa: E402
from bondgraph.drawing import draw  # noqa: E402
from bondgraph.plotting import plot  # noqa: E402
from bondgraph.results import to_csv  # noqa: E402
from bondgraph.simulate import simulate  # noqa: E402

T, N, K = 1.0, 0.25, 50.0


def build():
    bg = BondGraph("gear_train")
    bg.add(Se("T", T), One("w1"), I("J1", 0.02), TF("n", N), Zero("shaft"),
           C("k", 1.0 / K), One("w2"), I("J2", 0.5), R("b2", 0.4))
    bg.connect("T", "w1")
    bg.connect("w1", "J1")
    bg.connect("w1", "n.p1")
    bg.connect("n.p2", "shaft")
    bg.connect("shaft", "k")
    bg.connect("shaft", "w2")
    bg.connect("w2", "J2")
    bg.connect("w2", "b2")
    return bg


def main(argv=None):
    out = output_dir("gear_train", first_paragraph(__doc__), argv)
    bg = build()
    eqs = derive_equations(bg)
    print(eqs)
    res = simulate(eqs, (0.0, 30.0), t_eval=np.linspace(0.0, 30.0, 901))
    print(f"final shaft twist {res['q_k'][-1]:.4f} (T/(n k) = {T / (N * K):.4f})")
    draw(bg, os.path.join(out, "gears.svg"))
    draw(bg, os.path.join(out, "gears.png"))
    to_csv(res, os.path.join(out, "states.csv"))
    plot(res, ["q_k", "p_J1", "p_J2"], units={"q_k": "rad", "p_J1": "N m s",
                                             "p_J2": "N m s"},
         title="gear train, torque step", path=os.path.join(out, "states.png"))
    print(f"results in {out}")


if __name__ == "__main__":
    main()
