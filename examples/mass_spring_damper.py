"""Mass-spring-damper: build, check causality, print the equations, simulate, plot.

::

    Se:F ⇀ 1:v ⇀ I:mass
              ⇀ C:spring
              ⇀ R:damper

Writes ``msd.svg`` (the causal bond graph), ``msd.json`` (the model file),
``states.csv`` and ``states.png`` into ``out/mass_spring_damper/`` (or ``--out``).
The step response settles at the static deflection ``F/k``.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import first_paragraph, output_dir  # noqa: E402

from bondgraph import C, BondGraph, I, One, R, Se, assign_causality, derive_equations  # noqa: E402
from bondgraph.export import to_latex  # noqa: E402
from bondgraph.drawing import draw  # noqa: E402
from bondgraph.modelfile import save  # noqa: E402
from bondgraph.plotting import plot  # noqa: E402
from bondgraph.results import to_csv  # noqa: E402
from bondgraph.simulate import simulate  # noqa: E402


def build(m=1.0, k=4.0, b=0.8, F=2.0):
    """The graph; numbers become parameters with these defaults."""
    bg = BondGraph("msd")
    bg.add(Se("F", F), One("v"), I("mass", m), C("spring", 1.0 / k), R("damper", b))
    bg.connect("F", "v")
    for name in ("mass", "spring", "damper"):
        bg.connect("v", name)
    return bg


def main(argv=None):
    out = output_dir("mass_spring_damper", first_paragraph(__doc__), argv)
    bg = build()
    print(assign_causality(bg).report())
    eqs = derive_equations(bg)
    print(to_latex(eqs))
    res = simulate(eqs, (0.0, 15.0), t_eval=np.linspace(0.0, 15.0, 601))
    print(f"final extension {res['q_spring'][-1]:.4f} (static F/k = {2.0 / 4.0:.4f})")
    draw(bg, os.path.join(out, "msd.svg"))
    save(bg, os.path.join(out, "msd.json"))
    to_csv(res, os.path.join(out, "states.csv"), energy=True)
    plot(res, ["q_spring", "p_mass", "H"], units={"q_spring": "m", "p_mass": "kg m/s",
                                                 "H": "J"},
         title="mass-spring-damper step response", path=os.path.join(out, "states.png"))
    print(f"results in {out}")


if __name__ == "__main__":
    main()
