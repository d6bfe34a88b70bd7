"""Top support: restoring spring-dampers on the top's x, y, z and the hook load
(physics note 12).

The paper only calls the top forces "restoring". The string hangs from the
hook: on each translation of the top point a spring ``k`` [N/m] and a damper
``c`` [N·s/m] to the fixed derrick, and on ``z`` (down) the hook load
``F_h = −W``, the string's weight ``W = μ L g`` (off-bottom rotation), so that
the rigid z-translation is in equilibrium at ``z = 0``::

    string.x ── 1 ─┬─ C: 1/k        string.z ── 1 ─┬─ C: 1/k
                   └─ R: c                         ├─ R: c
                                                   └─ Se: −W  (upward)
"""

from __future__ import annotations

import math

from bondgraph import C, R, Se
from bondgraph.exceptions import ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence
    from bondgraph_components.drillstring import DrillString

__all__ = ["add_top_support", "DEFAULT_STIFFNESS", "DEFAULT_DAMPING"]

#: Stiff but not numerically stiff: the 21.5 t string on 1e7 N/m rings at ~3.4 Hz.
DEFAULT_STIFFNESS = 1.0e7
#: Damping ratio about 0.5 on the top's z-translation of the Table 1 string
#: (eigenvalues about -50 ± 83i s⁻¹); heavier damping only adds fast, stiff
#: real modes (8e5 N·s/m gave -532 s⁻¹ and halved explicit step sizes).
DEFAULT_DAMPING = 1.0e5


def add_top_support(string: DrillString, stiffness: float = DEFAULT_STIFFNESS,
                    damping: float = DEFAULT_DAMPING, hook_load: bool = True,
                    axes: Sequence[str] = ("x", "y", "z")) -> DrillString:
    """Add the top support to a :class:`~bondgraph_components.drillstring.DrillString`.

    The elements are added inside the string's sub-model, on the coordinate
    junctions of ``x``, ``y``, ``z`` (the top point is ``r``), named
    ``support_k<axis>``, ``support_c<axis>`` and ``hook``.

    Parameters
    ----------
    string : DrillString
    stiffness : float
        Spring stiffness per axis [N/m] (0: none).
    damping : float
        Damper per axis [N·s/m] (0: none).
    hook_load : bool
        Hold the string's weight with a constant force on ``z`` [N].
    axes : sequence of str
        Which of ``"x"``, ``"y"``, ``"z"`` are supported.

    Returns
    -------
    DrillString
        ``string``, with the support added.
    """
    for pname, value in (("stiffness", stiffness), ("damping", damping)):
        if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
            raise ParameterError(f"top support: {pname}={value!r}; expected a number >= 0")
    for axis in axes:
        if axis not in ("x", "y", "z"):
            raise ParameterError(f"top support: axis {axis!r}; expected 'x', 'y' or 'z'")
        if stiffness > 0:
            string.add(C(f"support_k{axis}", 1.0 / stiffness))
            string.connect(f"j_{axis}", f"support_k{axis}")
        if damping > 0:
            string.add(R(f"support_c{axis}", damping))
            string.connect(f"j_{axis}", f"support_c{axis}")
    if hook_load:
        # Off bottom the hook carries the whole string (in the fluid, if any;
        # along a deviated hole its weight's component along the path).
        string.add(Se("hook", -string.axial_buoyed_weight))
        string.connect("hook", "j_z")
    return string
