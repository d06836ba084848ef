"""Relative formulation (Section 4): the oscillator in displacements relative to the wheel.

u_v = spring compression, including the static sag m_v g / k_v (Eq. 28). The inertia term uses the
absolute acceleration of the mass, u_w'' + u_v'' (Eq. 30), where u_w'' = A[chi_b u_b] is the
convective acceleration of the road profile, Eq. (33), with its Dirac impulses at the supports.
The beam rows take the force of Eq. (42) = m_v (g - A - u_v''), which yields Eqs. (43)-(48).
"""

from __future__ import annotations

import sympy as sp

from .beam import g
from .element import Element, normalise_oscillator
from .kinematics import Chain
from .wheel import c_v, k_v, m_v, wheel_acceleration

u_r = Chain.named("u_r", order=3, real=True)    # physical relative displacement [m]
q_r = Chain.named("q_r", order=3, real=True)    # normalised, q_r = sqrt(m_v) u_r [kg^1/2 m]


def derive() -> Element:
    """Element of the relative formulation in normalised coordinates (Eqs. 47-48)."""
    convective = wheel_acceleration()                                     # Eq. (33)
    oscillator = m_v * (convective + u_r[2]) + c_v * u_r[1] + k_v * u_r[0] - m_v * g   # Eq. (34)
    force = m_v * (g - convective - u_r[2])                               # Eq. (35) / (42)
    spring = k_v * u_r[0] + c_v * u_r[1]                                   # Eq. (29)
    norm = lambda e: sp.expand(normalise_oscillator(e, u_r, q_r))        # noqa: E731
    element = Element(
        formulation="relative",
        osc=q_r,
        residual_v=sp.expand(norm(oscillator) / sp.sqrt(m_v)),
        force=norm(force),
        force_output=norm(spring),
    )
    element.derive_blocks()
    return element
