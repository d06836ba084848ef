"""The peers movosc's engines are measured against, written plainly, as a user would write them.

Both integrate the absolute formulation (Eqs. 21-26) with matrices assembled densely from the
paper's closed forms (Eqs. 4b, 6, 12, 16-20, 22-24) in NumPy: no generated kernels, no structure.

* numpy_newmark: the Newmark loop (beta, gamma) with numpy.linalg.solve on the dense
  (n_v + n_b)^2 matrix every step, on the same event-aligned grid as movosc (at a crossing node the
  step arrives with the window of the interval before and restarts with the window after, as in
  EQUATIONS.md 4b), so it must agree with the reference engine to round-off;
* scipy_dop853: scipy.integrate.solve_ivp(method="DOP853", rtol=1e-8, atol=1e-8) on the first-order
  form y = [q, q'], integrated piece by piece between the crossings (the right-hand side jumps
  there), evaluated at the grid nodes. It is explicit, so the highest retained mode limits its step.
"""

from __future__ import annotations

import math

import numpy as np
from movosc.runtime.model import Scenario


class AbsoluteMatrices:
    """c(t), k(t), p(t) of Eqs. (23)-(24) (m = identity), assembled densely with NumPy."""

    def __init__(self, scenario: Scenario):
        b = scenario.beam
        self.L, self.rhoA, self.g = b.length, b.mass_per_length, scenario.analysis.gravity
        self.n_b, self.n_v = scenario.n_modes, len(scenario.oscillators)
        self.j = np.arange(1, self.n_b + 1, dtype=float)
        omega = (self.j * math.pi / self.L) ** 2 * math.sqrt(b.bending_stiffness / self.rhoA)   # Eq. 6d
        self.omega2, self.xi = omega ** 2, 2 * b.damping_ratio * omega                          # Eq. 6b
        m_b = self.rhoA * self.L
        odd = self.j % 2 == 1
        self.p_static = np.where(odd, 2 * self.g * math.sqrt(2 * m_b) / (self.j * math.pi), 0.0) if b.self_weight \
            else np.zeros(self.n_b)                                                              # Eq. 6c
        self.amp = math.sqrt(2 / m_b)                                                            # Eq. 4b
        o = scenario.oscillators
        self.m = np.array([x.mass for x in o])
        self.c = np.array([x.damping for x in o])
        self.k = np.array([x.stiffness for x in o])
        self.laws = [x.law for x in o]

    def kinematics(self, t: float):
        z = np.array([law.z(t, self.L) for law in self.laws], dtype=float)
        zd = np.array([law.zd(t) for law in self.laws], dtype=float)
        return z, zd

    def on_deck(self, t: float) -> np.ndarray:
        z, _ = self.kinematics(t)
        return ((z > 0) & (z < self.L)).astype(float)

    def __call__(self, t: float, chi: np.ndarray):
        """(c, k, p) at t with the window values chi (one-sided at a crossing)."""
        z, zd = self.kinematics(t)
        arg = np.outer(self.j, z) * math.pi / self.L
        Phi = self.amp * np.sin(arg)                                                   # Eq. 17c
        dPhi = self.amp * (self.j * math.pi / self.L)[:, None] * np.cos(arg)          # Eqs. 12, 17d
        Cvb = (self.c * chi)[:, None] * Phi.T                                          # Eq. 16d
        Kvb = (self.k * chi)[:, None] * Phi.T                                          # Eq. 16e
        Lvb = (self.c * chi * zd)[:, None] * dPhi.T                                    # Eq. 16f
        s = 1 / np.sqrt(self.m)
        nv = self.n_v
        n = nv + self.n_b
        c = np.zeros((n, n))
        k = np.zeros((n, n))
        c[:nv, :nv] = np.diag(self.c / self.m)                                         # Eq. 25b
        c[:nv, nv:] = -s[:, None] * Cvb
        c[nv:, :nv] = -Cvb.T * s[None, :]
        c[nv:, nv:] = np.diag(self.xi) + Phi @ Cvb                                     # Eq. 20a
        k[:nv, :nv] = np.diag(self.k / self.m)                                         # Eq. 25a
        k[:nv, nv:] = -s[:, None] * (Kvb + Lvb)
        k[nv:, :nv] = -Kvb.T * s[None, :]
        k[nv:, nv:] = np.diag(self.omega2) + Phi @ (Kvb + Lvb)                         # Eq. 20b
        p = np.zeros(n)
        p[nv:] = self.p_static + self.g * Phi @ (self.m * chi)                         # Eqs. 20c-d
        return c, k, p

    def initial_state(self) -> np.ndarray:
        """Eq. (26): oscillators at rest, beam in its static state."""
        x = np.zeros(self.n_v + self.n_b)
        x[self.n_v:] = self.p_static / self.omega2
        return x


def normalised(scenario: Scenario, x: np.ndarray) -> np.ndarray:
    """movosc's state (vehicle displacements in m, then modes) in the peers' mass-normalised
    coordinates (sqrt(m_i) y_i, then modes): rows of x (..., n)."""
    s = np.sqrt([o.mass for o in scenario.oscillators])
    out = np.array(x, dtype=float, copy=True)
    out[..., :s.size] *= s
    return out


def _window(M: AbsoluteMatrices, t: np.ndarray, i: int, after: bool) -> np.ndarray:
    """The window in the interval before (after=False) or after node i: its value there is unambiguous."""
    if after:
        tm = 0.5 * (t[i] + t[i + 1]) if i + 1 < t.size else t[i] + 1e-9
    else:
        tm = 0.5 * (t[i - 1] + t[i])
    return M.on_deck(tm)


def numpy_newmark(scenario: Scenario, t: np.ndarray, events, beta: float = 0.25, gamma: float = 0.5,
                  x0: np.ndarray | None = None):
    """Dense NumPy Newmark on the nodes t; `events` the nodes where a window changes; x0 the initial
    state in these mass-normalised coordinates (default Eq. 26). Returns x, v, a."""
    M = AbsoluteMatrices(scenario)
    x0 = M.initial_state() if x0 is None else np.array(x0, dtype=float)
    return newmark_loop(t, events, x0, lambda i, after: M(t[i], _window(M, t, i, after)), beta, gamma)


def newmark_loop(t: np.ndarray, events, x0: np.ndarray, system, beta: float = 0.25,
                 gamma: float = 0.5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The plain Newmark loop of the peers (identity mass, mass-normalised coordinates), starting at
    rest in x0: system(i, after) gives (C, K, p) at node i in the interval before (after=False) or
    after it; at the `events` nodes the acceleration restarts from the after-side system. x, v, a."""
    N, n = t.size, x0.size
    X, V, A = np.empty((N, n)), np.empty((N, n)), np.empty((N, n))
    x, v = x0, np.zeros(n)
    c, k, p = system(0, True)
    a = p - c @ v - k @ x
    X[0], V[0], A[0] = x, v, a
    eye = np.eye(n)
    for i in range(1, N):
        h = t[i] - t[i - 1]
        c, k, p = system(i, False)
        xp = x + h * v + h * h * (0.5 - beta) * a
        vp = v + h * (1.0 - gamma) * a
        a = np.linalg.solve(eye + gamma * h * c + beta * h * h * k, p - c @ vp - k @ xp)
        x = xp + beta * h * h * a
        v = vp + gamma * h * a
        if i in events:
            c, k, p = system(i, True)
            a = p - c @ v - k @ x
        X[i], V[i], A[i] = x, v, a
    return X, V, A


def scipy_dop853(scenario: Scenario, t: np.ndarray, events, rtol: float = 1e-8, atol: float = 1e-8,
                 x0: np.ndarray | None = None):
    """solve_ivp(DOP853) piece by piece between the event nodes; states at the nodes t. Returns x, v."""
    from scipy.integrate import solve_ivp

    M = AbsoluteMatrices(scenario)
    n = M.n_v + M.n_b
    cuts = sorted({0, t.size - 1} | {i for i in events if 0 < i < t.size - 1})
    y = np.concatenate([M.initial_state() if x0 is None else np.array(x0, dtype=float), np.zeros(n)])
    X, V = np.empty((t.size, n)), np.empty((t.size, n))
    X[0], V[0] = y[:n], y[n:]
    for i0, i1 in zip(cuts[:-1], cuts[1:]):
        chi = _window(M, t, i0, True)

        def rhs(tt, yy, chi=chi):
            c, k, p = M(tt, chi)
            q, qd = yy[:n], yy[n:]
            return np.concatenate([qd, p - c @ qd - k @ q])

        sol = solve_ivp(rhs, (t[i0], t[i1]), y, method="DOP853", rtol=rtol, atol=atol, t_eval=t[i0:i1 + 1])
        if not sol.success:
            raise RuntimeError(sol.message)
        X[i0:i1 + 1], V[i0:i1 + 1] = sol.y[:n].T, sol.y[n:].T
        y = sol.y[:, -1]
    return X, V
