"""Assemble small symbolic systems (n_b modes x n_v oscillators) from element blocks.

Used to check the Appendix identities and to compare with the paper's matrix equations. Each
oscillator i gets its own symbols (m_i, c_i, k_i, z_i, ...) and each mode n its own point values
at each oscillator (phi_n_i, dphi_n_i, ddphi_n_i) and support slopes (dphi0_n, dphil_n).
"""

from __future__ import annotations

import sympy as sp

from .wheel import D0, D1, c_v, k_v, m_v, z

POINT = ("phi", "dphi", "ddphi")


def oscillator_symbols(i: int) -> dict[sp.Symbol, sp.Symbol]:
    """Rename the element's oscillator symbols to those of oscillator i."""
    return {
        m_v: sp.Symbol(f"m_{i}", positive=True), c_v: sp.Symbol(f"c_{i}", nonnegative=True),
        k_v: sp.Symbol(f"k_{i}", positive=True), z[0]: sp.Symbol(f"z_{i}", real=True),
        z[1]: sp.Symbol(f"zd_{i}", real=True), z[2]: sp.Symbol(f"zdd_{i}", real=True),
        D0: sp.Symbol(f"delta0_{i}"), D1: sp.Symbol(f"deltal_{i}"),
    }


def mode_symbols(i: int, row: int | None, col: int | None) -> dict[sp.Symbol, sp.Symbol]:
    """Rename the test (j) and trial (k) point values to modes `row` and `col` at oscillator i."""
    out = {}
    for idx, n in (("j", row), ("k", col)):
        if n is None:
            continue
        for p in POINT:
            out[sp.Symbol(f"{p}_{idx}")] = sp.Symbol(f"{p}_{n}_{i}")
        out[sp.Symbol(f"dphi0_{idx}")] = sp.Symbol(f"dphi0_{n}")
        out[sp.Symbol(f"dphil_{idx}")] = sp.Symbol(f"dphil_{n}")
    return out


def instance(expr: sp.Expr, i: int, row: int | None, col: int | None) -> sp.Expr:
    return expr.xreplace({**oscillator_symbols(i), **mode_symbols(i, row, col)})


def beam_diagonal(n_b: int) -> dict[str, sp.Matrix]:
    """The beam's own modal matrices (Eq. 5): I, Xi_b = diag(xi_n), Omega_b^2 = diag(omega2_n)."""
    xi = [sp.Symbol(f"xi_{n}") for n in range(1, n_b + 1)]
    om2 = [sp.Symbol(f"omega2_{n}") for n in range(1, n_b + 1)]
    return {"m": sp.eye(n_b), "c": sp.diag(*xi), "k": sp.diag(*om2), "p": sp.Matrix([sp.Symbol(f"ps_{n}") for n in range(1, n_b + 1)])}


def assemble(blocks: dict[str, sp.Expr], n_b: int, n_v: int, deltas: bool = True) -> dict[str, sp.Matrix]:
    """Full normalised matrices m, c, k (size n_v + n_b, oscillators first) and load p.

    With deltas=True the delta parts (names *_d0, *_dl) are added times the symbols
    delta0_i, deltal_i; with deltas=False they are dropped.
    """
    n = n_v + n_b
    beam = beam_diagonal(n_b)
    out = {name: sp.zeros(n, n) for name in ("m", "c", "k")}
    out["p"] = sp.zeros(n, 1)
    for name in ("m", "c", "k"):
        out[name][n_v:, n_v:] = beam[name]
    out["p"][n_v:, 0] = beam["p"]

    def get(name: str, i: int, row: int | None, col: int | None) -> sp.Expr:
        val = instance(blocks.get(name, sp.Integer(0)), i, row, col)
        if deltas:
            for tag, marker in (("d0", "delta0"), ("dl", "deltal")):
                if f"{name}_{tag}" in blocks:
                    val += instance(blocks[f"{name}_{tag}"], i, row, col) * sp.Symbol(f"{marker}_{i}")
        return val

    for i in range(1, n_v + 1):
        r = i - 1
        for name in ("m", "c", "k"):
            out[name][r, r] += get(f"{name}_vv", i, None, None)
            for a in range(1, n_b + 1):
                out[name][r, n_v + a - 1] += get(f"{name}_vb", i, None, a)
                out[name][n_v + a - 1, r] += get(f"{name}_bv", i, a, None)
                for b in range(1, n_b + 1):
                    out[name][n_v + a - 1, n_v + b - 1] += get(f"{name}_bb", i, a, b)
        out["p"][r, 0] += get("p_v", i, None, None)
        for a in range(1, n_b + 1):
            out["p"][n_v + a - 1, 0] += get("p_b", i, a, None)
    return out
