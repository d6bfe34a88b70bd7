"""The modal basis on a string layout: mode-shape values on the layout's
composite quadrature and the weighted modal integrals built from them.

Every integral the kinematics need is of the form ``L^a int_0^1 p(s) f_i(s)
g_j(s) ds`` with ``p`` a piecewise-constant property of the layout (mass,
rigidity, weight per length) and ``f``, ``g`` mode shapes or their
derivatives; plus point values at the bit (``s = 1``), where the lumped
bottom-hole assembly sits. For one uniform section these reduce to the closed
forms of :func:`bondgraph_components.drillstring.modes.modal_integrals` (the tests check
the agreement to 1e-13).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .layout import StringLayout
from .section import ParameterError
from .modes import (gauss_legendre, lateral_betas, lateral_shapes, modal_integrals, sine_shapes,
                    sine_wavenumbers)

__all__ = ["ModalBasis", "SHAPES"]

#: Mode-shape families (note D3): ``"clamped-free"`` the uniform string's sines
#: and clamped-free beam (the paper's eqs. 4-5), ``"layout"`` the eigenfunctions
#: of the layout's own continuous problem (:mod:`.eigenshapes`), ``"auto"`` the
#: first for the paper's string (one uniform section in air, no lateral
#: supports, no tension stiffening), the second otherwise.
SHAPES = ("auto", "clamped-free", "layout")


def resolve_shapes(shapes: str, layout: StringLayout, supports=(), tension: bool = False) -> str:
    """The family ``"auto"`` stands for on ``layout`` (see :data:`SHAPES`);
    ``tension``: the model has the foreshortening (tension stiffening), whose
    lateral modes the uniform beam's shapes are not."""
    if shapes not in SHAPES:
        raise ParameterError(f"shapes={shapes!r}; expected one of {SHAPES}")
    if shapes == "auto":
        paper = layout.uniform and not tuple(supports) and not tension
        return "clamped-free" if paper else "layout"
    if shapes == "clamped-free" and tuple(supports):
        raise ParameterError(f"lateral_supports={tuple(supports)!r} with shapes="
                             f"'clamped-free': the uniform clamped-free shapes hold the "
                             f"string nowhere but at the top; expected shapes='layout'")
    return shapes


class ModalBasis:
    """Shape values of the lateral (``N``), axial (``Z``) and torsional (``Y``)
    families on the quadrature nodes of ``layout``.

    Parameters
    ----------
    layout : StringLayout
    n_lat, n_z, n_r : int
        Mode counts (``n_lat = max(n_x, n_y)``: x and y share the shapes).
    index : {"corrected", "paper"}
        Wavenumbers of the sine families (physics note 1; clamped-free shapes).
    shapes : {"clamped-free", "layout", "auto"}
        The families (:data:`SHAPES`).
    bit_load : float
        Layout shapes: the compressive bit force [N] of the static tension
        ``T(z) = W_below(z) - bit_load`` the lateral shapes are computed at.
    tension : bool
        Layout shapes: include that tension (the model's foreshortening);
        off: bending alone.
    supports : sequence of float
        Layout shapes: depths [m] where the string is held laterally.
    elements : int
        Layout shapes: about this many finite elements for the lateral family.
    axial_top : {"clamped", "free"}
        Layout shapes: the axial family's top condition (free: a constant hook
        load; the shapes are then ``phi - phi(0)``, :mod:`.eigenshapes`).
    bit_stiffness : float
        Layout shapes: an axial spring [N/m] at the bit (the rock) in the
        axial family's eigenproblem.
    along_hole : AlongHole, optional
        Layout shapes: the lateral family's tension is the axial component of
        the weight below (:mod:`.along_hole`) instead of the vertical weight.
    """

    def __init__(self, layout: StringLayout, n_lat: int, n_z: int, n_r: int,
                 index: str = "corrected", shapes: str = "clamped-free",
                 bit_load: float = 0.0, tension: bool = False, supports=(),
                 elements: int = 1200, axial_top: str = "clamped",
                 bit_stiffness: float = 0.0, along_hole=None):
        self.layout = layout
        self.along_hole = along_hole
        self.n_lat, self.n_z, self.n_r, self.index = n_lat, n_z, n_r, index
        self.shapes = resolve_shapes(shapes, layout, supports, tension)
        self.supports = tuple(sorted(float(z) for z in supports))
        self.axial_top, self.bit_stiffness = axial_top, float(bit_stiffness)
        if self.shapes == "layout":
            self._layout_families(bit_load, tension, elements)
            return
        n_sin = max(n_z, n_r)
        top = max([0.0] + list(lateral_betas(n_lat)) + list(sine_wavenumbers(n_sin, index)))
        # Products of two shapes oscillate at up to twice the highest wavenumber.
        self.s, self.w, self.k = layout.quadrature(2.0 * top + 8.0)
        s = self.s
        self.N = [lateral_shapes(n_lat, s, d) for d in range(3)]
        S = [sine_shapes(n_sin, s, d, index=index) for d in range(2)]
        self.Z = [a[:n_z] for a in S]
        self.Y = [a[:n_r] for a in S]
        self.N_tip = lateral_shapes(n_lat, 1.0)
        tip = sine_shapes(n_sin, 1.0, index=index)
        self.Z_tip, self.Y_tip = tip[:n_z], tip[:n_r]

    def _layout_families(self, bit_load, tension, elements):
        from .eigenshapes import BeamModes, RodModes
        lay = self.layout
        self.rods = {"Z": RodModes(lay.depths, lay.EA, lay.mu, lay.bha_mass, self.n_z,
                                   top=self.axial_top, tip_stiffness=self.bit_stiffness),
                     "Y": RodModes(lay.depths, lay.GI_p, lay.polar, lay.bha_inertia,
                                   self.n_r)}
        self.beam = BeamModes(lay, self.n_lat, bit_load=bit_load, tension=tension,
                              supports=self.supports, elements=elements,
                              along_hole=self.along_hole) \
            if self.n_lat else None
        if self.beam is not None:
            # Element-aligned: exact for the piecewise-cubic lateral shapes, and
            # the elements are short against every rod wavelength.
            self.s, self.w = self.beam.rule()
            self.k = np.clip(np.searchsorted(lay.edges, self.s, side="right") - 1, 0,
                             len(lay.sections) - 1)
        else:
            top = max([0.0] + [float(r.kappa[-1].max()) * lay.L for r in self.rods.values()
                               if r.n])
            self.s, self.w, self.k = lay.quadrature(2.0 * top + 8.0)
        s = self.s
        self.N = [self.values("N", s, d) for d in range(3)]
        self.Z = [self.values("Z", s, d) for d in range(2)]
        self.Y = [self.values("Y", s, d) for d in range(2)]
        self.N_tip, self.Z_tip, self.Y_tip = (self.values(f, 1.0) for f in "NZY")

    def values(self, family: str, s, derivative: int = 0) -> np.ndarray:
        """Shape values ``d^j f_i / ds^j`` of ``family`` (``"N"``, ``"Z"``, ``"Y"``)
        at ``s`` (array): shape ``(n,) + s.shape``.

        Parameters
        ----------
        family : {"N", "Z", "Y"}
        s : array_like
            Positions ``z / L``.
        derivative : int
            Order of the ``s``-derivative (at most 2 for layout lateral shapes).
        """
        s = np.asarray(s, dtype=float)
        n = {"N": self.n_lat, "Z": self.n_z, "Y": self.n_r}[family]
        if self.shapes == "clamped-free":
            if family == "N":
                return lateral_shapes(n, s, derivative)
            return sine_shapes(n, s, derivative, index=self.index)
        if family == "N":
            if self.beam is None:
                return np.zeros((0,) + s.shape)
            return self.beam.values(s, derivative)
        return self.rods[family].values(s, derivative)

    # -- the integrals the kinematics use; exact closed forms on one section -----------
    @property
    def _single(self) -> bool:
        return len(self.layout.sections) == 1 and self.shapes == "clamped-free"

    def lateral_gram(self, prop) -> np.ndarray:
        """``int p N_i N_j ds``."""
        if self._single:
            return prop[0] * self._closed.lateral_gram
        return self.gram(prop, self.N[0])

    def lateral_mean(self, prop) -> np.ndarray:
        """``int p N_i ds``."""
        if self._single:
            return prop[0] * self._closed.lateral_mean
        return self.mean(prop, self.N[0])

    def curvature_gram(self, prop) -> np.ndarray:
        """``int p N_i'' N_j'' ds``."""
        if self._single:
            return prop[0] * self._closed.lateral_curvature
        return self.gram(prop, self.N[2])

    def sine_gram(self, prop, n, family="Z") -> np.ndarray:
        """``int p S_i S_j ds`` of the first ``n`` axial (``"Z"``) or torsional
        (``"Y"``) shapes."""
        if self._single:
            return prop[0] * self._closed.sine_gram[:n, :n]
        return self.gram(prop, self._sine(family, n, 0))

    def sine_mean(self, prop, n, family="Z") -> np.ndarray:
        """``int p S_i ds``."""
        if self._single:
            return prop[0] * self._closed.sine_mean[:n]
        return self.mean(prop, self._sine(family, n, 0))

    def slope_gram(self, prop, n, family="Z") -> np.ndarray:
        """``int p S_i' S_j' ds``."""
        if self._single:
            return prop[0] * self._closed.sine_slope[:n, :n]
        return self.gram(prop, self._sine(family, n, 1))

    def _sine(self, family, n, d):
        return (self.Z if family == "Z" else self.Y)[d][:n]

    @cached_property
    def _closed(self):
        return modal_integrals(self.n_lat, max(self.n_z, self.n_r), index=self.index)

    def _prop(self, per_section) -> np.ndarray:
        return np.asarray(per_section, dtype=float)[self.k]

    def gram(self, per_section, f, g=None) -> np.ndarray:
        """``int_0^1 p f_i g_j ds`` for shape arrays ``f`` (n, K) and ``g`` (m, K)."""
        same = g is None
        g = f if g is None else g
        out = (f * (self._prop(per_section) * self.w)) @ g.T
        # Exactly symmetric (the products round differently above and below
        # the diagonal).
        return (out + out.T) / 2 if same else out

    def mean(self, per_section, f) -> np.ndarray:
        """``int_0^1 p f_i ds``."""
        return f @ (self._prop(per_section) * self.w)

    def node_mean(self, values, f) -> np.ndarray:
        """``int_0^1 h f_i ds`` for a function ``h`` given by its node values."""
        return f @ (np.asarray(values, dtype=float) * self.w)

    def total(self, per_section) -> float:
        """``int_0^1 p ds`` (exact: a sum over the sections)."""
        return float(np.asarray(per_section, dtype=float) @ np.diff(self.layout.edges))

    def weighted(self, values, f, g) -> np.ndarray:
        """``int_0^1 h f_i g_j ds`` for a function ``h`` given by its node values."""
        out = (f * (np.asarray(values, dtype=float) * self.w)) @ g.T
        return (out + out.T) / 2 if f is g else out

    @cached_property
    def geometric_gram(self) -> np.ndarray:
        """``int_0^1 N_i' N_j' ds`` (the slope Gram matrix of the lateral shapes)."""
        return (self.N[1] * self.w) @ self.N[1].T

    def slope_gram_to(self, s_p: float, nodes: int | None = None) -> np.ndarray:
        """``F(s_p) = int_0^{s_p} N_i' N_j' ds`` (the foreshortening of the centre
        line above ``s_p``, note D4). A Gauss rule on ``[0, s_p]``: the integrand
        is smooth there, whatever the sections."""
        s_p = float(s_p)
        if s_p <= 0.0 or not self.n_lat:
            return np.zeros((self.n_lat, self.n_lat))
        if self.shapes == "layout":
            x, w = self.beam.rule(0.0, s_p)
            d = self.beam.values(x, 1)
            out = (d * w) @ d.T
            return (out + out.T) / 2
        top = lateral_betas(self.n_lat)[-1] if self.n_lat else 0.0
        m = nodes or int(np.ceil(0.6 * 2 * top * s_p)) + 40
        x, w = gauss_legendre(m)
        d = lateral_shapes(self.n_lat, s_p * x, 1)
        out = (d * (s_p * w)) @ d.T
        return (out + out.T) / 2
