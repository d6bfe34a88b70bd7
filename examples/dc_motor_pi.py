"""DC motor with a PI speed loop: inputs, a modulated source and an integrator state.

The power part is a DC motor (as in ``dc_motor.py``, with a faster armature)
with a load torque; the controller sets the armature voltage from the
measured speed::

    MSe:V ⇀ 1:i ⇀ GY:k ⇀ 1:w ⇀ I:J                 ω = p_J / J
              ⇀ R:Ra        ⇀ R:b
              ⇀ I:La        ⇀ Se:T_load           (input T_load, opposing)

    MSf:error ⇀ C:integral                         q̇_integral = ω_sp − ω

    V = K_p (ω_sp − ω) + K_i q_integral            (ω_sp: input)

Nothing here is special to control: ``V`` is a modulated effort source whose
law reads the rotor's momentum ``p_J`` (a state) and the input ``omega_sp``;
the integral of the speed error is the displacement of a unit capacitor fed
by a modulated flow source of that error. (That capacitor's "energy"
``q²/2`` is counted in ``H``; it is not physical. Signal blocks in the core
will replace the pair.)

With integral action the steady speed is the set-point exactly, whatever the
load, and the steady state follows by hand: ``i = (b ω_sp + T_load)/k``,
``V = Ra i + k ω_sp``, ``q_integral = V / K_i``. Writes ``loop.svg``,
``states.csv`` and ``speed.png`` into ``out/dc_motor_pi/``.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import output_dir  # noqa: E402

from bondgraph import (GY, MSe, MSf, BondGraph, C, I, Input, One, R, Se,  # noqa: E402
                       assign_causality, derive_equations)
from bondgraph.export.draw import draw  # noqa: E402
from bondgraph.plotting import plot  # noqa: E402
from bondgraph.results import to_csv  # noqa: E402
from bondgraph.simulate import simulate  # noqa: E402

#: Motor: Ra [Ω], La [H], k [N·m/A = V·s/rad], J [kg·m²], b [N·m·s/rad].
RA, LA, K, J, B = 1.0, 0.05, 0.05, 0.01, 0.001
#: PI gains: K_p [V·s/rad], K_i [V/rad]. The closed loop's characteristic
#: polynomial is La J s³ + (Ra J + La b) s² + (Ra b + k² + k K_p) s + k K_i;
#: these gains put its roots at -9.5, -6.6 and -4.0 1/s (no oscillation; the
#: PI's zero at -K_i/K_p still gives a set-point step some 20 % overshoot).
KP, KI = 1.2, 2.5


def build(kp=KP, ki=KI):
    """The motor and its PI speed loop; inputs ``omega_sp`` [rad/s] and
    ``T_load`` [N·m]; outputs ``omega`` [rad/s], ``current`` [A] and
    ``voltage`` [V]."""
    bg = BondGraph("dc_motor_pi")
    omega_sp = Input("omega_sp")
    bg.add(One("i"), R("Ra", RA), I("La", LA), GY("k", K), One("w"), I("J", J), R("b", B),
           Se("T_load", Input("T_load")), C("integral", 1.0))
    omega = bg["J"].state / bg["J"].parameter
    bg.add(MSf("error", omega_sp - omega),
           MSe("V", kp * (omega_sp - omega) + ki * bg["integral"].state))
    for tail, head in (("V", "i"), ("i", "Ra"), ("i", "La"), ("i", "k.p1"), ("k.p2", "w"),
                       ("w", "J"), ("w", "b"), ("w", "T_load"), ("error", "integral")):
        bg.connect(tail, head)
    bg.output("omega", omega)
    bg.output("current", bg["La"].state / bg["La"].parameter)
    bg.output("voltage", bg["V"].value)
    return bg


def steady_state(omega_sp, T_load):
    """The hand-derived steady state: ``(current [A], voltage [V], q_integral)``."""
    i = (B * omega_sp + T_load) / K
    v = RA * i + K * omega_sp
    return i, v, v / KI


def inputs(t_step=3.0, T_load=0.02):
    """Set-point 10 rad/s from t = 0; the load torque steps at ``t_step`` [s]."""
    return {"omega_sp": 10.0, "T_load": lambda t: T_load if t >= t_step else 0.0}


def main(argv=None):
    out = output_dir("dc_motor_pi", __doc__.splitlines()[0], argv)
    bg = build()
    print(assign_causality(bg).report())
    eqs = derive_equations(bg)
    t = np.linspace(0.0, 6.0, 601)
    res = simulate(eqs, (0.0, 6.0), inputs=inputs(), t_eval=t, max_step=0.01)
    i, v, _ = steady_state(10.0, 0.02)
    final = res.evaluate(["omega", "current", "voltage"])
    print(f"final speed {final['omega'][-1]:.4f} rad/s (set-point 10), current "
          f"{final['current'][-1]:.4f} A (steady {i:.4f}), voltage {final['voltage'][-1]:.4f} V "
          f"(steady {v:.4f})")
    draw(bg, os.path.join(out, "loop.svg"))
    to_csv(res, os.path.join(out, "states.csv"), names=["omega", "current", "voltage"])
    plot(res, ["omega", "current", "voltage"], units={"omega": "rad/s", "current": "A",
                                                      "voltage": "V"},
         title="DC motor, PI speed loop: set-point step, load step at 3 s",
         path=os.path.join(out, "speed.png"))
    print(f"results in {out}")


if __name__ == "__main__":
    main()
