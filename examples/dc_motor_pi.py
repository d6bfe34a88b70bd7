"""DC motor with a PI speed loop: inputs, a tachometer, signal blocks and a
modulated source.

The power part is a DC motor (as in ``dc_motor.py``, with a faster armature)
with a load torque; the controller, built from signal blocks, sets the
armature voltage from the measured speed::

    MSe:V ⇀ 1:i ⇀ GY:k ⇀ 1:w ⇀ I:J                 ω = p_J / J
              ⇀ R:Ra        ⇀ R:b
              ⇀ I:La        ⇀ Se:T_load           (input T_load, opposing)
                            ⇀ Df:tach             (reads ω, takes no power)

    Constant:setpoint ─┐
                       Sum:error (+ -) ── PID:pi ── V.u
    tach ──────────────┘

    V = K_p (ω_sp − ω) + x_pi,  ẋ_pi = K_i (ω_sp − ω)      (ω_sp: input)

The blocks are elements like the others (``bg.link`` joins a signal output to
an input); the PI's integral is a state of the equations (``x_pi``), its gains
are the named parameters ``Kp_pi`` and ``Ki_pi``, and the tachometer draws no
power, so ``H`` is the motor's energy alone.

With integral action the steady speed is the set-point exactly, whatever the
load, and the steady state follows by hand: ``i = (b ω_sp + T_load)/k``,
``V = Ra i + k ω_sp``, ``x_pi = V``. Writes ``loop.svg``, ``states.csv`` and
``speed.png`` into ``out/dc_motor_pi/``.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import first_paragraph, output_dir  # noqa: E402

from bondgraph import (GY, PID, BondGraph, Constant, FlowSensor, I, Input, MSe,  # noqa: E402
                       One, R, Se, Signal, Sum, assign_causality, derive_equations)
from bondgraph.drawing import draw  # noqa: E402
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
    ``T_load`` [N·m]; outputs ``omega`` [rad/s] and ``current`` [A]; the
    voltage is the PI's output signal, ``s_pi.out`` [V], in every result."""
    bg = BondGraph("dc_motor_pi")
    bg.add(One("i"), R("Ra", RA), I("La", LA), GY("k", K), One("w"), I("J", J), R("b", B),
           Se("T_load", Input("T_load")), MSe("V", Signal("u")), FlowSensor("tach"),
           Constant("setpoint", Input("omega_sp")), Sum("error", "+-"),
           PID("pi", K_p=kp, K_i=ki))
    for tail, head in (("V", "i"), ("i", "Ra"), ("i", "La"), ("i", "k.p1"), ("k.p2", "w"),
                       ("w", "J"), ("w", "b"), ("w", "T_load"), ("w", "tach")):
        bg.connect(tail, head)
    for source, target in (("setpoint", "error.in1"), ("tach", "error.in2"),
                           ("error", "pi.in"), ("pi", "V.u")):
        bg.link(source, target)
    bg.output("omega", bg["J"].state / bg["J"].parameter)
    bg.output("current", bg["La"].state / bg["La"].parameter)
    return bg


def steady_state(omega_sp, T_load):
    """The hand-derived steady state: ``(current [A], voltage [V], x_pi [V])``."""
    i = (B * omega_sp + T_load) / K
    v = RA * i + K * omega_sp
    return i, v, v


def inputs(t_step=3.0, T_load=0.02):
    """Set-point 10 rad/s from t = 0; the load torque steps at ``t_step`` [s]."""
    return {"omega_sp": 10.0, "T_load": lambda t: T_load if t >= t_step else 0.0}


def main(argv=None):
    out = output_dir("dc_motor_pi", first_paragraph(__doc__), argv)
    bg = build()
    print(assign_causality(bg).report())
    eqs = derive_equations(bg)
    t = np.linspace(0.0, 6.0, 601)
    res = simulate(eqs, (0.0, 6.0), inputs=inputs(), t_eval=t, max_step=0.01)
    i, v, _ = steady_state(10.0, 0.02)
    final = res.evaluate(["omega", "current", "s_pi.out"])
    print(f"final speed {final['omega'][-1]:.4f} rad/s (set-point 10), current "
          f"{final['current'][-1]:.4f} A (steady {i:.4f}), voltage {final['s_pi.out'][-1]:.4f} V "
          f"(steady {v:.4f})")
    draw(bg, os.path.join(out, "loop.svg"))
    to_csv(res, os.path.join(out, "states.csv"), names=["omega", "current", "s_pi.out"])
    plot(res, ["omega", "current", "s_pi.out"], units={"omega": "rad/s", "current": "A",
                                                       "s_pi.out": "V"},
         title="DC motor, PI speed loop: set-point step, load step at 3 s",
         path=os.path.join(out, "speed.png"))
    print(f"results in {out}")


if __name__ == "__main__":
    main()
