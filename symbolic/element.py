"""The contribution of one oscillator to one pair of modes (j, k): the element of either formulation.

An element is two residual rows, linear in the degrees of freedom:

    oscillator row   r_v  (the oscillator's own equation, normalised by 1/sqrt(m_v))
    beam row j       r_b  = -chi_b(z) phi_j(z) f      (the oscillator's share of Eq. 5)

with the degrees of freedom q_v (the oscillator, normalised: q_v = sqrt(m_v) u) and q_k (the beam's
trial mode). Reading off the coefficients of (q, q', q'') gives the element blocks of the
normalised matrices k, c, m (Eqs. 24, 48); their delta parts are kept separately as coefficients
of delta(z) and delta(z - l_b) (Eq. 37c, 40c, 44c), and the constant part gives the load p.

Because each beam row is -chi_b phi_j times the interaction force, every beam-row block factors as
(projection weight of mode j) x (force coefficient of column k): the oscillator couples to the beam
with rank <= 3. :meth:`Element.mode_coupling` returns that factorisation, checked to be exact.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from functools import lru_cache

from .beam import point_force_projection, window
from .kinematics import Chain
from .wheel import D0, D1, at_point, m_v, q_k, test, z

MATRICES = ("k", "c", "m")  # coefficient of q, q', q''


@dataclass
class Element:
    """Element equations of one formulation, in the normalised coordinates of the paper."""

    formulation: str
    osc: Chain                      # the oscillator coordinate q_v and its derivatives
    residual_v: sp.Expr             # oscillator row (normalised)
    force: sp.Expr                  # interaction force f (N), positive pressing on the deck
    force_output: sp.Expr           # the force as the paper outputs it (Eq. 50 or Eq. 29)
    blocks: dict[str, sp.Expr] = field(default_factory=dict)

    @property
    def residual_b(self) -> sp.Expr:
        """Beam row j: the oscillator's modal force, Eq. (5), moved to the left-hand side."""
        return sp.expand(-_projection() * self.force)

    def dofs(self) -> dict[str, Chain]:
        return {"v": self.osc, "b": q_k}

    def derive_blocks(self) -> dict[str, sp.Expr]:
        """Element blocks X_rc (row r, column c in {v, b}), delta parts, and the loads."""
        rows = {"v": self.residual_v, "b": self.residual_b}
        out: dict[str, sp.Expr] = {}
        for r, res in rows.items():
            for c, chain in self.dofs().items():
                for order, name in enumerate(MATRICES):
                    coef = sp.expand(sp.diff(res, chain[order]))
                    parts = split_deltas(coef)
                    out[f"{name}_{r}{c}"] = at_point(parts["regular"])
                    for tag in ("d0", "dl"):
                        if parts[tag] != 0:
                            out[f"{name}_{r}{c}_{tag}"] = at_point(parts[tag])
            zero = {s: 0 for ch in self.dofs().values() for s in ch.symbols}
            load = -res.xreplace(zero)
            if split_deltas(sp.expand(load))["d0"] != 0:
                raise AssertionError("impulsive load")
            out[f"p_{r}"] = at_point(sp.expand(load))
        self.blocks = out
        return out

    def force_coefficients(self, expr: sp.Expr | None = None) -> dict[str, sp.Expr]:
        """f = f_0 + sum of coefficients x dofs (linear), delta parts split; point symbols."""
        expr = sp.expand(self.force if expr is None else expr)
        out = {}
        for c, chain in self.dofs().items():
            for order, name in enumerate(MATRICES):
                parts = split_deltas(sp.expand(sp.diff(expr, chain[order])))
                out[f"f{name}_{c}"] = at_point(parts["regular"])
                for tag in ("d0", "dl"):
                    if parts[tag] != 0:
                        out[f"f{name}_{c}_{tag}"] = at_point(parts[tag])
        zero = {s: 0 for ch in self.dofs().values() for s in ch.symbols}
        out["f_0"] = at_point(sp.expand(expr.xreplace(zero)))
        return out

    def mode_coupling(self) -> dict[str, sp.Expr]:
        """Factor every beam-row block as P_j * (minus a force coefficient), P_j = chi_b phi_j.

        Returns the per-mode quantities of column k (oscillator-row entries and force
        coefficients) and raises if any beam-row block does not factor exactly.
        """
        blocks = self.blocks or self.derive_blocks()
        forces = self.force_coefficients()
        weight = at_point(window(z[0]) * test.phi(z[0]))
        for name, expr in blocks.items():
            if not name.split("_")[1].startswith("b"):
                continue
            if name.startswith("p_"):
                fac = forces["f_0"]
            else:
                mat, rc, *tag = name.split("_")
                fac = -forces["_".join([f"f{mat}", rc[1], *tag])]
            if sp.expand(expr - weight * fac) != 0:
                raise AssertionError(f"beam block {name} does not factor as P_j x force")
        return forces


@lru_cache(maxsize=1)
def _projection() -> sp.Expr:
    """Weight of the point force on test mode j: Eq. (1) projected on phi_j (Eq. 5), by SymPy."""
    return point_force_projection(test, z[0])


def split_deltas(expr: sp.Expr) -> dict[str, sp.Expr]:
    """expr = regular + d0 * delta(z) + dl * delta(z - l_b)."""
    d0 = sp.expand(sp.diff(expr, D0))
    dl = sp.expand(sp.diff(expr, D1))
    regular = sp.expand(expr.xreplace({D0: 0, D1: 0}))
    if sp.diff(d0, D0) != 0 or sp.diff(dl, D1) != 0 or sp.diff(d0, D1) != 0:
        raise AssertionError("products of deltas")
    return {"regular": regular, "d0": d0, "dl": dl}


def normalise_oscillator(expr: sp.Expr, physical: Chain, normalised: Chain) -> sp.Expr:
    """Substitute u = q_v / sqrt(m_v) on the whole chain (the paper's normalisation)."""
    return expr.xreplace({p: n / sp.sqrt(m_v) for p, n in zip(physical.symbols, normalised.symbols)})
