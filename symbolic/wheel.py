"""One oscillator and the road profile under its wheel (Eqs. 9-11 and 30-33).

The beam deflection is expanded on one generic trial mode, u_b(z, t) = phi_k(z) q_k(t); every
quantity below is linear in q_k, so this single column carries the general case (superposition over
k). The wheel is windowed: it rides on the beam for 0 < z < l_b and on rigid ground outside.
"""

from __future__ import annotations

import sympy as sp

from .beam import GenericMode, l_b, window
from .kinematics import Chain, sift, total_derivative

# Oscillator i: mass [kg], viscous damping [N s/m], spring stiffness [N/m].
m_v = sp.Symbol("m_v", positive=True)
c_v = sp.Symbol("c_v", nonnegative=True)
k_v = sp.Symbol("k_v", positive=True)

# Horizontal kinematics of the oscillator: z [m], z' [m/s], z'' [m/s^2].
z = Chain.named("z", order=3, real=True)
# Modal coordinate of the trial mode k and its time derivatives.
trial = GenericMode(sp.Symbol("k", integer=True, positive=True))
test = GenericMode(sp.Symbol("j", integer=True, positive=True))
q_k = Chain.named("q_k", order=3, real=True)

# Opaque markers for the spatial Dirac deltas delta(z) and delta(z - l_b) evaluated on the path.
D0 = sp.Symbol("delta_0")
D1 = sp.Symbol("delta_l")


def beam_field() -> sp.Expr:
    """u_b at the oscillator position on the trial mode (Eq. 3)."""
    return trial.phi(z[0]) * q_k[0]


def _markers(expr: sp.Expr) -> sp.Expr:
    """Name the surviving deltas after sifting; a leftover delta' would be a derivation error."""
    zz = z[0]
    expr = expr.xreplace({sp.DiracDelta(zz): D0, sp.DiracDelta(zz - l_b): D1})
    if expr.has(sp.DiracDelta):
        raise AssertionError(f"unresolved delta after sifting: {expr}")
    return sp.expand(expr)


def wheel_displacement() -> sp.Expr:
    """u_w = chi_b(z) u_b(z, t), Eq. (9)."""
    return window(z[0]) * beam_field()


def wheel_velocity() -> sp.Expr:
    """du_w/dt along the path, sifted (Eqs. 10, 11b): the delta terms vanish since u_b = 0 at supports."""
    raw = total_derivative(wheel_displacement(), [z, q_k])
    return _markers(sift(raw, z[0], trial.boundary()))


def wheel_acceleration() -> sp.Expr:
    """A[chi_b u_b] at the oscillator, Eq. (33): the second total derivative of Eq. (9), sifted.

    Differentiating twice produces delta'(z) phi_k(z) terms; sifting turns them into
    -phi_k'(0) delta(z), which together with 2 delta(z) phi_k'(z) leaves z'^2 phi_k'(0) delta(z)
    (and the mirror term at z = l_b), the impulses of Eqs. (32b)-(33).
    """
    once = total_derivative(wheel_displacement(), [z, q_k])
    twice = total_derivative(once, [z, q_k])
    return _markers(sift(twice, z[0], trial.boundary()))


def at_point(expr: sp.Expr) -> sp.Expr:
    """Mode shapes at the oscillator position as plain symbols (phi_k, dphi_k, ddphi_k, phi_j)."""
    return test.at_point(trial.at_point(expr, z[0]), z[0])
