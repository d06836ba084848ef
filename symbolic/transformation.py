"""The Appendix transformation Gamma(t) between the two formulations (Eqs. A.1-A.9).

From Eq. (28), u_v = u^(a) + m_v g / k_v - u_w: in normalised coordinates (A.2)-(A.3)

    q_rel = q_abs - sqrt(m_v) chi_b(z) phi_k(z) q_k + sqrt(m_v) m_v g / k_v,

so Gamma has unit diagonal and the single block Gamma_vb,k = -sqrt(m_v) chi_b phi_k (A.4a).
Its time derivatives (A.6) are taken along the path, sifted like the wheel kinematics: Gamma'' then
carries the impulses that the absolute formulation hides.
"""

from __future__ import annotations

import sympy as sp

from .beam import g, window
from .kinematics import sift, total_derivative
from .system import assemble, instance
from .wheel import _markers, at_point, k_v, m_v, trial, z


def derive() -> dict[str, sp.Expr]:
    """Element entries of Gamma, Gamma', Gamma'' (column k) and the static offset (A.3)."""
    gamma = -sp.sqrt(m_v) * window(z[0]) * trial.phi(z[0])
    bc = trial.boundary()
    d1 = _markers(sift(total_derivative(gamma, [z]), z[0], bc))
    d2 = _markers(sift(total_derivative(total_derivative(gamma, [z]), [z]), z[0], bc))
    from .element import split_deltas

    parts = split_deltas(d2)
    return {
        "gamma_vb": at_point(gamma),
        "dgamma_vb": at_point(d1),
        "ddgamma_vb": at_point(parts["regular"]),
        "ddgamma_vb_d0": at_point(parts["d0"]),
        "ddgamma_vb_dl": at_point(parts["dl"]),
        "offset_v": sp.sqrt(m_v) * m_v * g / k_v,
    }


def matrices(entries: dict[str, sp.Expr], n_b: int, n_v: int) -> dict[str, sp.Matrix]:
    """Gamma, Gamma', Gamma'' and the offset vector for a small system (deltas as symbols)."""
    n = n_v + n_b
    out = {"G": sp.eye(n), "dG": sp.zeros(n, n), "ddG": sp.zeros(n, n), "offset": sp.zeros(n, 1)}
    for i in range(1, n_v + 1):
        out["offset"][i - 1, 0] = instance(entries["offset_v"], i, None, None)
        for a in range(1, n_b + 1):
            col = n_v + a - 1
            out["G"][i - 1, col] = instance(entries["gamma_vb"], i, None, a)
            out["dG"][i - 1, col] = instance(entries["dgamma_vb"], i, None, a)
            out["ddG"][i - 1, col] = (
                instance(entries["ddgamma_vb"], i, None, a)
                + instance(entries["ddgamma_vb_d0"], i, None, a) * sp.Symbol(f"delta0_{i}")
                + instance(entries["ddgamma_vb_dl"], i, None, a) * sp.Symbol(f"deltal_{i}")
            )
    return out


def identity_residuals(absolute: dict, relative: dict, n_b: int = 2, n_v: int = 2) -> dict[str, sp.Matrix]:
    """Left minus right sides of (A.7a-d) and Gamma Gamma~ - I (A.9); all must vanish identically."""
    A = assemble(absolute, n_b, n_v)
    R = assemble(relative, n_b, n_v)
    T = matrices(derive(), n_b, n_v)
    G, dG, ddG, off = T["G"], T["dG"], T["ddG"], T["offset"]
    inverse = sp.eye(n_b + n_v) - (G - sp.eye(n_b + n_v))   # A.9: flip the sign of the off-diagonal block
    return {
        "A.7a": G.T * R["m"] * G - sp.eye(n_b + n_v),
        "A.7b": G.T * (R["c"] * G + 2 * R["m"] * dG) - A["c"],
        "A.7c": G.T * (R["k"] * G + R["c"] * dG + R["m"] * ddG) - A["k"],
        "A.7d": G.T * (R["p"] - R["k"] * off) - A["p"],
        "A.9": G * inverse - sp.eye(n_b + n_v),
    }
