"""The paper's matrix equations, typed independently from EQUATIONS.md (not derived).

For n_b modes and n_v oscillators with symbolic positions, using the naming of symbolic/system.py
(phi_n_i = phi_n(z_i), dphi_n_i, ddphi_n_i, support slopes dphi0_n, dphil_n, window chi_i).
Windows are plain symbols X_i here, as the paper writes them; the derived matrices carry products
of Heaviside functions, which tests reduce with X_i^2 = X_i (valid off the supports).
"""

from __future__ import annotations

import sympy as sp


def symbols(n_b: int, n_v: int) -> dict:
    s = {}
    for i in range(1, n_v + 1):
        s[f"m{i}"] = sp.Symbol(f"m_{i}", positive=True)
        s[f"c{i}"] = sp.Symbol(f"c_{i}", nonnegative=True)
        s[f"k{i}"] = sp.Symbol(f"k_{i}", positive=True)
        s[f"zd{i}"] = sp.Symbol(f"zd_{i}", real=True)
        s[f"zdd{i}"] = sp.Symbol(f"zdd_{i}", real=True)
        s[f"X{i}"] = sp.Symbol(f"X_{i}")
        s[f"D0{i}"] = sp.Symbol(f"delta0_{i}")
        s[f"Dl{i}"] = sp.Symbol(f"deltal_{i}")
    return s


def paper_matrices(n_b: int, n_v: int, flip_L: bool = False) -> dict[str, sp.Matrix]:
    """Eqs. 16-17, 20, 24-25 (absolute) and 40-41, 44, 47-48 (relative), normalised."""
    s = symbols(n_b, n_v)
    I = range(1, n_v + 1)
    N = range(1, n_b + 1)
    Phi = sp.Matrix(n_b, n_v, lambda a, i: sp.Symbol(f"phi_{a + 1}_{i + 1}"))
    dPhi = sp.Matrix(n_b, n_v, lambda a, i: sp.Symbol(f"dphi_{a + 1}_{i + 1}"))
    ddPhi = sp.Matrix(n_b, n_v, lambda a, i: sp.Symbol(f"ddphi_{a + 1}_{i + 1}"))
    dphi0 = sp.Matrix([sp.Symbol(f"dphi0_{a}") for a in N])
    dphil = sp.Matrix([sp.Symbol(f"dphil_{a}") for a in N])
    Mv = sp.diag(*[s[f"m{i}"] for i in I])
    Cv = sp.diag(*[s[f"c{i}"] for i in I])
    Kv = sp.diag(*[s[f"k{i}"] for i in I])
    Xv = sp.diag(*[s[f"X{i}"] for i in I])
    Zd = sp.diag(*[s[f"zd{i}"] for i in I])
    Zdd = sp.diag(*[s[f"zdd{i}"] for i in I])
    D0 = sp.diag(*[s[f"D0{i}"] for i in I])
    D1 = sp.diag(*[s[f"Dl{i}"] for i in I])
    sv = sp.ones(n_v, 1)
    Mi = sp.diag(*[1 / sp.sqrt(s[f"m{i}"]) for i in I])       # M_v^-1/2
    Mh = sp.diag(*[sp.sqrt(s[f"m{i}"]) for i in I])           # M_v^1/2
    Xi_b = sp.diag(*[sp.Symbol(f"xi_{a}") for a in N])
    Om2 = sp.diag(*[sp.Symbol(f"omega2_{a}") for a in N])
    ps = sp.Matrix([sp.Symbol(f"ps_{a}") for a in N])
    g = sp.Symbol("g", positive=True)

    # absolute, Eqs. 16, 20, 24, 25
    Cvb = Cv * Xv * Phi.T
    Kvb = Kv * Xv * Phi.T
    Lvb = Cv * Xv * Zd * dPhi.T
    if flip_L:
        Lvb = -Lvb
    dCb = Phi * Cvb
    dKb = Phi * (Kvb + Lvb)
    pb = ps + g * Phi * Mv * Xv * sv
    c = sp.BlockMatrix([[Mv.inv() * Cv, -Mi * Cvb], [-Cvb.T * Mi, Xi_b + dCb]]).as_explicit()
    k = sp.BlockMatrix([[Mv.inv() * Kv, -Mi * (Kvb + Lvb)], [-Kvb.T * Mi, Om2 + dKb]]).as_explicit()
    m = sp.eye(n_b + n_v)
    p = sp.BlockMatrix([[sp.zeros(n_v, 1)], [pb]]).as_explicit()

    # relative, Eqs. 40, 44, 47-48 (44c in the windowed reading, EQUATIONS.md errata 8)
    tMvb = Mv * Xv * Phi.T
    tCvb = 2 * Mv * Xv * Zd * dPhi.T
    tKvb = Mv * Xv * (Zd**2 * ddPhi.T + Zdd * dPhi.T) + Mv * Zd**2 * (D0 * sv * dphi0.T - D1 * sv * dphil.T)
    tm = sp.BlockMatrix([[sp.eye(n_v), Mi * tMvb], [tMvb.T * Mi, sp.eye(n_b) + Phi * tMvb]]).as_explicit()
    tc = sp.BlockMatrix([[Mv.inv() * Cv, Mi * tCvb], [sp.zeros(n_b, n_v), Xi_b + Phi * tCvb]]).as_explicit()
    tk = sp.BlockMatrix([[Mv.inv() * Kv, Mi * tKvb], [sp.zeros(n_b, n_v), Om2 + Phi * Xv * tKvb]]).as_explicit()
    tp = sp.BlockMatrix([[Mh * sv * g], [pb]]).as_explicit()
    # un-normalised systems, Eqs. 21-22 and 45-46
    Ma = sp.BlockMatrix([[Mv, sp.zeros(n_v, n_b)], [sp.zeros(n_b, n_v), sp.eye(n_b)]]).as_explicit()
    Ca = sp.BlockMatrix([[Cv, -Cvb], [-Cvb.T, Xi_b + dCb]]).as_explicit()
    Ka = sp.BlockMatrix([[Kv, -Kvb - Lvb], [-Kvb.T, Om2 + dKb]]).as_explicit()
    Mr = sp.BlockMatrix([[Mv, tMvb], [tMvb.T, sp.eye(n_b) + Phi * tMvb]]).as_explicit()
    Cr = sp.BlockMatrix([[Cv, tCvb], [sp.zeros(n_b, n_v), Xi_b + Phi * tCvb]]).as_explicit()
    Kr = sp.BlockMatrix([[Kv, tKvb], [sp.zeros(n_b, n_v), Om2 + Phi * Xv * tKvb]]).as_explicit()
    pr = sp.BlockMatrix([[Mv * sv * g], [pb]]).as_explicit()
    return {"abs": {"m": m, "c": c, "k": k, "p": p}, "rel": {"m": tm, "c": tc, "k": tk, "p": tp},
            "abs_phys": {"m": Ma, "c": Ca, "k": Ka, "p": p}, "rel_phys": {"m": Mr, "c": Cr, "k": Kr, "p": pr},
            "vectors": {"a": Xv * Phi.T, "b": Xv * Zd * dPhi.T}}


def force_absolute_eq18(i: int, n_b: int) -> tuple[sp.Expr, dict]:
    """Eq. 18 for oscillator i with absolute coordinate u and modal states q, qd (normalised: u = q_v / sqrt(m))."""
    s = symbols(n_b, i)
    m, c, k, X, zd = s[f"m{i}"], s[f"c{i}"], s[f"k{i}"], s[f"X{i}"], s[f"zd{i}"]
    qv, qvd = sp.symbols("qv qvd")
    q = [sp.Symbol(f"q{a}") for a in range(1, n_b + 1)]
    qd = [sp.Symbol(f"qd{a}") for a in range(1, n_b + 1)]
    a = [X * sp.Symbol(f"phi_{n}_{i}") for n in range(1, n_b + 1)]
    b = [X * zd * sp.Symbol(f"dphi_{n}_{i}") for n in range(1, n_b + 1)]
    g = sp.Symbol("g", positive=True)
    u, ud = qv / sp.sqrt(m), qvd / sp.sqrt(m)
    f = m * g + k * (u - sum(x * y for x, y in zip(a, q))) + c * (ud - sum(x * y for x, y in zip(a, qd))
                                                              - sum(x * y for x, y in zip(b, q)))
    return f, {"qv": qv, "qvd": qvd, "q": q, "qd": qd}
