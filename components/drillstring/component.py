"""The drill string as a bond-graph component: an IC-field and its junctions.

:class:`DrillStringField` is the IC-field of Fig. 5 of the paper: one port per
generalised coordinate ``q = [x, y, z, θ, q_x, q_y, q_z, q_ψ]``, with the
kinetic co-energy ``T = ½ q̇ᵀ M(q) q̇`` and the potential ``V = ½ qᵀKq + V_g``
of :mod:`bondgraph_components.drillstring.kinematics`. Each port's effort is the
generalised force on its coordinate, its flow the coordinate's rate.

:class:`DrillString` is a sub-model holding the field with a 1-junction on
every coordinate (``j_<coord>``), so that any number of elements attach to a
coordinate; it exposes

* ``x``, ``y``, ``z``: the top point's translations (the top of the string is
  ``r``, since every mode shape vanishes at ``s = 0``);
* ``theta``: the rotation at the top, where a top drive attaches;
* ports made on demand along the string, through modulated transformers
  (eqs. 28–30): :meth:`DrillString.add_point` (a force at the centre-line
  point at ``z``: ``Γ(z, q)``, 3×n_q) and :meth:`DrillString.add_spin`
  (a torque about the axis at ``z``: ``Λ(z)``, 1×n_q).

Elements whose laws depend on the string's states (wall contact) are added
*inside* the sub-model with :meth:`DrillString.add`, so that their state
symbols are renamed with the instance.

Power convention: bonds run from the coordinate junctions into the field, and
from the point transformers' coordinate side into the junctions, so an
element bonded *towards* an exposed port delivers power into the string.
"""

import sympy

from bondgraph import BondGraph, ICField, MultiportTF, One
from bondgraph.exceptions import ParameterError

from .kinematics import string_energy
from .section import PipeSection

__all__ = ["DrillStringField", "DrillString"]


class DrillStringField(ICField):
    """IC-field of a flexible drill string (paper eqs. 12–24, 31–37).

    Parameters
    ----------
    name : str
    energy : StringEnergy
        From :func:`bondgraph_components.drillstring.kinematics.string_energy`.
    gravity : bool
        Include the gravity potential ``V_g`` (eq. 24, physics note 7).

    Notes
    -----
    ``M(q)`` is never inverted symbolically: the core leaves the velocities
    as the solution of ``M(q) v = p`` (mass-matrix form), which generated code
    solves by Cholesky. ``∂T/∂q`` at fixed velocities is given to the core
    from :meth:`StringEnergy.kinetic_gradient` (exact, and far cheaper than
    differentiating ``½ vᵀ M(q) v``).
    """

    def __init__(self, name, energy, gravity=True):
        potential = energy.strain_energy + (energy.gravity_potential if gravity else 0)

        def kinetic_gradient(q, v):
            # In the symbols the core passes (the field's states and velocities).
            rename = dict(zip(energy.q, q))
            return [g.xreplace(rename) for g in energy.kinetic_gradient(list(v))]

        super().__init__(name, list(energy.q), mass_matrix=energy.mass_matrix,
                         potential=potential, kinetic_gradient=kinetic_gradient)
        self.gravity = bool(gravity)
        self.string = energy

    def coordinate_symbol(self, coord):
        """The field's state symbol of a coordinate, e.g. ``q_ds.theta``."""
        try:
            return self.q[self.coord_names.index(coord)]
        except ValueError:
            raise ParameterError(f"drill string '{self.name}' has no coordinate {coord!r}; "
                                 f"its coordinates are {list(self.coord_names)}") from None


class DrillString(BondGraph):
    """The flexible drill string as a sub-model (see the module docstring).

    Parameters
    ----------
    name : str
        The sub-model's name (its default instance name).
    section : PipeSection or StringLayout, optional
        One uniform section — geometry, material and cross-section (``"ring"``
        default, ``"tube"``, ``"paper"``, or an eccentricity); Table 1 with
        the consistent wall by default — or a layout of several sections with
        a BHA body and drilling fluid
        (:class:`~bondgraph_components.drillstring.layout.StringLayout`).
    n_x, n_y, n_z, n_r : int
        Mode counts: lateral x, lateral y, axial, torsional (default 4, 4, 4, 2:
        18 coordinates with the rigid x, y, z, θ).
    rotation : {"exact", "taylor"}
        Twist rotation (physics note 6): exact (default) or the paper's Taylor form.
    quad_nodes : int, optional
        Gauss nodes of the twist-dependent integrals.
    gravity : bool
        Gravity potential on (default).
    mode_index : {"corrected", "paper"}
        Axial and torsional wavenumbers (physics note 1).
    foreshortening : bool
        Tension stiffening of the lateral modes (note D4); off by default.
    shapes : {"auto", "clamped-free", "layout"}
        Mode shapes (note D3; :func:`~bondgraph_components.drillstring.kinematics.string_energy`).
    lateral_supports : sequence of float
        Depths [m] where the string is held laterally (layout shapes).
    bit_load : float
        The weight on bit [N] the lateral layout shapes are computed at.
    axial_top : {"clamped", "free"}
        The top's condition of the layout's axial shapes.
    bit_stiffness : float
        The rock's axial stiffness [N/m] at the bit in the axial shapes.
    along_hole : AlongHole or dict, optional
        The deviated hole the string follows (note W6): ``z`` is the measured
        depth, gravity acts along the path; None (default): vertical.
    """

    def __init__(self, name="string", section=None, n_x=4, n_y=4, n_z=4, n_r=2,
                 rotation="exact", quad_nodes=None, gravity=True, mode_index="corrected",
                 foreshortening=False, shapes="auto", lateral_supports=(), bit_load=0.0,
                 axial_top="clamped", bit_stiffness=0.0, along_hole=None):
        super().__init__(name)
        section = PipeSection() if section is None else section
        self.section = section
        self.energy = string_energy(section, n_x=n_x, n_y=n_y, n_z=n_z, n_r=n_r,
                                    rotation=rotation, quad_nodes=quad_nodes,
                                    mode_index=mode_index, foreshortening=foreshortening,
                                    shapes=shapes, lateral_supports=lateral_supports,
                                    bit_load=bit_load, axial_top=axial_top,
                                    bit_stiffness=bit_stiffness, along_hole=along_hole)
        self.layout = self.energy.layout
        self.field = DrillStringField("ds", self.energy, gravity=gravity)
        self.add(self.field)
        self.coords = self.field.coord_names
        self._to_state = dict(zip(self.energy.q, self.field.q))
        for c in self.coords:
            self.add(One(f"j_{c}"))
            self.connect(f"j_{c}", f"ds.{c}")
        for c in ("x", "y", "z", "theta"):
            self.expose(c, f"j_{c}")

    @property
    def along_hole(self):
        """The deviated hole the string follows (note W6), or None."""
        return self.energy.along_hole

    @property
    def axial_buoyed_weight(self) -> float:
        """What the hook carries off bottom [N]: the buoyed weight's component
        along the path (the layout's buoyed weight in a vertical hole)."""
        return self.energy.axial_buoyed_weight

    # -- symbols --------------------------------------------------------------------
    def state(self, coord):
        """State symbol of a coordinate's displacement (``q_ds.<coord>``)."""
        return self.field.coordinate_symbol(coord)

    def position(self, z):
        """Centre-line position at depth ``z`` [m] in the inertial frame (3 expressions
        of the string's states)."""
        return self.energy.centreline_position(self._s(z)).xreplace(self._to_state)

    def twist(self, z):
        """Twist ``ψ(z)`` [rad] as an expression of the string's states."""
        return self.energy.twist(self._s(z)).xreplace(self._to_state)

    def spin_rate_row(self, z):
        """``Λ(z)``: the absolute spin rate at ``z`` is ``Λ(z)·q̇``."""
        return self.energy.rotation_jacobian(self._s(z))

    def _s(self, z):
        L = self.layout.L
        try:
            z = float(z)
        except (TypeError, ValueError):
            raise ParameterError(f"drill string '{self.name}': depth z={z!r}; expected a "
                                 f"number in [0, {L}] m") from None
        if not 0.0 <= z <= L:
            raise ParameterError(f"drill string '{self.name}': depth z={z!r} m is outside the "
                                 f"string; expected 0 <= z <= L = {L} m")
        return z / L

    # -- attachment points ------------------------------------------------------------
    def add_point(self, name, z, axes=("x", "y", "z")):
        """A force port at the centre-line point at depth ``z`` (eqs. 28–29).

        Adds the modulated transformer ``<name>`` with modulus ``Γ(z, q)`` (the
        rows of ``axes``) and exposes its point side as ``<name>_<axis>``: the
        flow there is the point's velocity along the inertial axis, the effort
        the force along it. Returns the transformer's point-side ports (for
        elements added inside the string); the parent graph reaches them as
        ``<instance>.<name>_<axis>``.
        """
        rows = {"x": 0, "y": 1, "z": 2}
        bad = [a for a in axes if a not in rows]
        if bad or not axes:
            raise ParameterError(f"drill string '{self.name}': axes={axes!r}; expected a "
                                 f"non-empty subset of ('x', 'y', 'z')")
        gamma = self.energy.centreline_jacobian(self._s(z)).xreplace(self._to_state)
        gamma = gamma.extract([rows[a] for a in axes], list(range(gamma.shape[1])))
        return self._transformer(name, gamma, [f"{name}_{a}" for a in axes], list(axes))

    def add_spin(self, name, z):
        """A torque port about the string's axis at depth ``z`` (eq. 30): the flow
        is the absolute spin rate ``θ̇ + ψ̇(z)``, the effort the torque. Exposed as
        ``<name>``."""
        lam = self.spin_rate_row(z)
        return self._transformer(name, lam, [name], ["spin"])[0]

    def add_node(self, name, z, axes=("x", "y"), spin=False):
        """A station at depth ``z`` where several elements act on the same point:
        the point transformer ``<name>`` (axes of ``Γ(z, q)``) and, with
        ``spin=True``, the spin transformer ``<name>_spin`` (``Λ(z)``), each
        point-side port on a 1-junction (``<name>_j<axis>``, ``<name>_jspin``)
        whose flow is the point's velocity (spin rate) and to which any number
        of elements attach: bonded from the junction, an element absorbs power
        (an R-field); bonded towards it, it delivers power (a force source).

        Returns ``{axis: junction name}`` (and ``"spin"``).
        """
        ports = self.add_point(name, z, axes=axes)
        out = {}
        # Bonds from the junction into the transformer: the junction's flow is
        # then the point's velocity (spin rate) with its sign.
        for axis, port in zip(axes, ports):
            j = f"{name}_j{axis}"
            self.add(One(j))
            self.connect(j, port)
            out[axis] = j
        if spin:
            port = self.add_spin(f"{name}_spin", z)
            self.add(One(f"{name}_jspin"))
            self.connect(f"{name}_jspin", port)
            out["spin"] = f"{name}_jspin"
        return out

    def _transformer(self, name, matrix, exposed, b_ports):
        matrix = sympy.Matrix(matrix)
        cols = [j for j in range(matrix.shape[1]) if any(matrix[i, j] != 0
                                                         for i in range(matrix.shape[0]))]
        coords = [self.coords[j] for j in cols]
        tf = MultiportTF(name, matrix.extract(list(range(matrix.shape[0])), cols),
                         a_ports=[f"a_{c}" for c in coords], b_ports=b_ports)
        self.add(tf)
        for c in coords:
            self.connect(f"{name}.a_{c}", f"j_{c}")
        for port, b in zip(exposed, b_ports):
            self.expose(port, f"{name}.{b}")
        return [f"{name}.{b}" for b in b_ports]
