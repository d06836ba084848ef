"""Absolute formulation (Section 3): the oscillator in absolute displacements, Eqs. (7)-(8), (14)-(25).

The oscillator coordinate u^(a) is measured from the static equilibrium of the mass on undeformed
ground, so Eq. (7) has no gravity term and the weight enters the force (Eq. 8) explicitly.
Only the wheel *velocity* is needed (Eqs. 10-11), and it is impulse-free: the absolute formulation
has no Dirac terms, which the derivation confirms (no delta part survives).
"""

from __future__ import annotations

import sympy as sp

from .beam import g
from .element import Element, normalise_oscillator
from .kinematics import Chain
from .wheel import c_v, k_v, m_v, wheel_displacement, wheel_velocity

u_a = Chain.named("u_a", order=3, real=True)    # physical absolute displacement [m]
q_a = Chain.named("q_a", order=3, real=True)    # normalised, q_a = sqrt(m_v) u_a [kg^1/2 m]


def derive() -> Element:
    """Element of the absolute formulation in normalised coordinates (Eqs. 23-24)."""
    u_w, du_w = wheel_displacement(), wheel_velocity()
    stroke, rate = u_a[0] - u_w, u_a[1] - du_w
    oscillator = m_v * u_a[2] + c_v * rate + k_v * stroke          # Eq. (7)
    force = m_v * g + k_v * stroke + c_v * rate                     # Eq. (8)
    norm = lambda e: sp.expand(normalise_oscillator(e, u_a, q_a))  # noqa: E731
    element = Element(
        formulation="absolute",
        osc=q_a,
        residual_v=sp.expand(norm(oscillator) / sp.sqrt(m_v)),
        force=norm(force),
        force_output=norm(force),                                   # Eq. (50)
    )
    element.derive_blocks()
    if any(name.endswith(("_d0", "_dl")) for name in element.blocks):
        raise AssertionError("the absolute formulation must be impulse-free")
    return element
