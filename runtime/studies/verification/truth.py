"""Independent truths for the verification suite, written from closed forms, never from movosc.

Nothing here imports the assembly, the generated kernels or the Newmark engine: the mode shapes,
frequencies and loads are typed in again from the beam theory, so a wrong coefficient in the
simulation cannot leak into its own reference.

- `moving_force`: Fryba's modal series for a constant force P crossing an undamped simply supported
  beam at constant speed (forced phase and the free vibration after exit), mode by mode in closed
  form; superposition gives a stream of equal forces.
- `influence_modal` / `influence_exact`: the static deflection at x under a point load at z, by the
  modal series and by the elementary beam formula, with the a-priori truncation bound.
- `moving_mass`: a separate RK4 integrator of the moving-mass modal equations (a mass rigidly
  riding on the deck, convective acceleration included), the k -> infinity limit of an oscillator.

Units SI; deflections positive downward; z from the left support.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BeamData:
    """Simply supported Euler-Bernoulli beam: span l [m], EJ [N m^2], rhoA [kg/m]."""

    length: float
    EJ: float
    rhoA: float

    def omega(self, j) -> np.ndarray:
        """omega_j = (j pi / l)^2 sqrt(EJ / rhoA) [rad/s]."""
        return (np.asarray(j, dtype=float) * math.pi / self.length) ** 2 * math.sqrt(self.EJ / self.rhoA)

    @property
    def f1(self) -> float:
        """Fundamental frequency [Hz]."""
        return float(self.omega(1)) / (2 * math.pi)

    def phi(self, j, z) -> np.ndarray:
        """Mass-orthonormal mode shapes sqrt(2/(rhoA l)) sin(j pi z / l), shape (len(z), len(j))."""
        j = np.atleast_1d(np.asarray(j, dtype=float))
        z = np.atleast_1d(np.asarray(z, dtype=float))
        return math.sqrt(2 / (self.rhoA * self.length)) * np.sin(np.outer(z, j) * math.pi / self.length)

    def dphi(self, j, z) -> np.ndarray:
        j = np.atleast_1d(np.asarray(j, dtype=float))
        z = np.atleast_1d(np.asarray(z, dtype=float))
        k = j * math.pi / self.length
        return math.sqrt(2 / (self.rhoA * self.length)) * k * np.cos(np.outer(z, k))

    def ddphi(self, j, z) -> np.ndarray:
        j = np.atleast_1d(np.asarray(j, dtype=float))
        k = j * math.pi / self.length
        return -(k ** 2) * self.phi(j, z)

    def static_midspan(self, P: float) -> float:
        """P l^3 / (48 EJ): midspan deflection under P at midspan [m]."""
        return P * self.length ** 3 / (48 * self.EJ)

    def speed_parameter(self, v: float) -> float:
        """Fryba's alpha = v / (2 f_1 l) = (pi v / l) / omega_1."""
        return abs(v) / (2 * self.f1 * self.length)

    def speed_for(self, alpha: float) -> float:
        return 2 * alpha * self.f1 * self.length


def _modal_amplitude(beam: BeamData, P: float, j: np.ndarray) -> np.ndarray:
    """2 P l^3 / (pi^4 EJ j^4): the static-modal deflection scale of mode j under P."""
    return 2 * P * beam.length ** 3 / (math.pi ** 4 * beam.EJ * j ** 4)


def _eta(alpha_j: np.ndarray, w: np.ndarray, s: np.ndarray, T: float) -> np.ndarray:
    """Static-normalised modal response eta_j(s) to sin(Omega_j s) on 0 <= s <= T, free after.

    eta'' / w^2 + eta = sin(Omega s) with Omega = alpha_j w, from rest; alpha_j = 1 by the limit.
    s: (N,) time since entry; alpha_j, w: (J,). Returns (N, J); zero for s < 0.
    """
    s = s[:, None]
    r = alpha_j[None, :]
    ww = w[None, :]
    Om = r * ww

    def forced(tau):
        res = np.abs(1 - r) < 1e-9
        den = np.where(res, 1.0, 1 - r * r)
        eta = np.where(res, 0.5 * (np.sin(ww * tau) - ww * tau * np.cos(ww * tau)),
                       (np.sin(Om * tau) - r * np.sin(ww * tau)) / den)
        deta = np.where(res, 0.5 * ww * ww * tau * np.sin(ww * tau),
                        Om * (np.cos(Om * tau) - np.cos(ww * tau)) / den)
        return eta, deta

    eta_f, _ = forced(np.clip(s, 0.0, T))
    eT, dT = forced(np.full_like(s, T))
    tau = np.maximum(s - T, 0.0)
    eta_free = eT * np.cos(ww * tau) + dT / ww * np.sin(ww * tau)
    out = np.where(s <= T, eta_f, eta_free)
    return np.where(s < 0, 0.0, out)


def moving_force(beam: BeamData, P: float, v: float, x: float, t: np.ndarray, modes: int = 61,
                 entries=(0.0,)) -> np.ndarray:
    """u(x, t) under equal constant forces P crossing at speed v > 0 (entering z = 0 at `entries`).

    Fryba (1999), Vibration of Solids and Structures under Moving Loads, Ch. 1: per mode
    q_j'' + omega_j^2 q_j = P phi_j(v t) on the deck, free vibration after exit (t > l/v).
    Undamped; the first `modes` modes (the series converges like j^-4).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    j = np.arange(1, modes + 1, dtype=float)
    w = beam.omega(j)
    alpha_j = (j * math.pi * v / beam.length) / w
    T = beam.length / v
    shape = _modal_amplitude(beam, P, j) * np.sin(j * math.pi * x / beam.length)
    u = np.zeros(t.size)
    for te in entries:
        u += _eta(alpha_j, w, t - te, T) @ shape
    return u


def refine_max(f, t: np.ndarray, y: np.ndarray, rounds: int = 3, points: int = 41) -> tuple[float, float]:
    """Maximum of a smooth function f(t) sampled as y on t: dense resampling around the best nodes."""
    k = int(np.argmax(y))
    best_t, best_y = float(t[k]), float(y[k])
    lo, hi = t[max(k - 1, 0)], t[min(k + 1, t.size - 1)]
    for _ in range(rounds):
        tt = np.linspace(lo, hi, points)
        yy = f(tt)
        k = int(np.argmax(yy))
        if yy[k] > best_y:
            best_t, best_y = float(tt[k]), float(yy[k])
        h = tt[1] - tt[0]
        lo, hi = best_t - h, best_t + h
    return best_y, best_t


def moving_force_peak(beam: BeamData, P: float, v: float, t_end: float, x: float | None = None,
                      modes: int = 61, entries=(0.0,), per_period: int = 400,
                      t_start: float = 0.0) -> tuple[float, float]:
    """max over t_start <= t <= t_end of u(x, t) (x = midspan by default): (value [m], instant [s])."""
    x = beam.length / 2 if x is None else x
    n = int(math.ceil((t_end - t_start) * beam.f1 * per_period)) + 2
    t = np.linspace(t_start, t_end, n)
    f = lambda tt: moving_force(beam, P, v, x, np.clip(tt, t_start, t_end), modes, entries)  # noqa: E731
    return refine_max(f, t, f(t))


def fryba_daf(beam: BeamData, alpha: float, free_periods: float = 1.0, modes: int = 61,
              phase: str = "all") -> float:
    """Peak midspan DAF max_t u(l/2, t) / (P l^3 / 48 EJ) of a force crossing at speed parameter alpha.

    phase: "forced" (0 <= t <= l/v), "free" (the `free_periods` T_1 after exit) or "all" (both).
    """
    v = beam.speed_for(alpha)
    T = beam.length / v
    t0, t1 = {"forced": (0.0, T), "free": (T, T + free_periods / beam.f1),
              "all": (0.0, T + free_periods / beam.f1)}[phase]
    peak, _ = moving_force_peak(beam, 1.0, v, t1, modes=modes, t_start=t0)
    return peak / beam.static_midspan(1.0)


# --- static influence lines ----------------------------------------------------------------------
def influence_modal(beam: BeamData, P: float, x: float, z: np.ndarray, modes: int) -> np.ndarray:
    """Static deflection at x under P at z by the n-mode modal series sum 2Pl^3/(pi^4 EJ j^4) sin sin."""
    z = np.atleast_1d(np.asarray(z, dtype=float))
    j = np.arange(1, modes + 1, dtype=float)
    amp = _modal_amplitude(beam, P, j) * np.sin(j * math.pi * x / beam.length)
    return np.sin(np.outer(z, j) * math.pi / beam.length) @ amp


def influence_exact(beam: BeamData, P: float, x: float, z: np.ndarray) -> np.ndarray:
    """Elementary beam formula: u(x) = P b x (l^2 - b^2 - x^2) / (6 EJ l) for x <= z (b = l - z), mirrored."""
    z = np.atleast_1d(np.asarray(z, dtype=float))
    l = beam.length  # noqa: E741
    # measured from the support nearer to x, b is the distance of the load from the other support
    xx = np.where(x <= z, x, l - x)
    b = np.where(x <= z, l - z, z)
    return P * b * xx * (l * l - b * b - xx * xx) / (6 * beam.EJ * l)


def truncation_bound(beam: BeamData, P: float, modes: int, x: float) -> float:
    """Bound on |exact - n-mode modal| static deflection at x for any load position:
    sum_{j>n} 2Pl^3/(pi^4 EJ j^4) |sin(j pi x / l)| (summed to j = 20000, plus the integral tail)."""
    j = np.arange(modes + 1, 20001, dtype=float)
    tail = np.sum(np.abs(np.sin(j * math.pi * x / beam.length)) / j ** 4) + 1 / (3 * 20000.0 ** 3)
    return 2 * P * beam.length ** 3 / (math.pi ** 4 * beam.EJ) * float(tail)


# --- moving mass (k -> infinity) -------------------------------------------------------------------
def rk4_across(rhs, y: np.ndarray, a: float, b: float, crossings, substeps: int) -> np.ndarray:
    """y advanced from a to b by classical RK4, `substeps` steps on each piece of [a, b] cut at the
    crossings inside it (where the coefficients jump); rhs(time, y) is evaluated 1e-9 h inside a
    piece at its ends (its one-sided value there), so each piece keeps the fourth order."""
    cuts = [a] + [x for x in crossings if a < x < b] + [b]
    for a_, b_ in zip(cuts[:-1], cuts[1:]):
        h = (b_ - a_) / substeps
        eps = 1e-9 * h
        for k in range(substeps):
            s = a_ + k * h
            k1 = rhs(s + eps, y)
            k2 = rhs(s + h / 2, y + h / 2 * k1)
            k3 = rhs(s + h / 2, y + h / 2 * k2)
            k4 = rhs(s + h - eps, y + h * k3)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


def moving_mass(beam: BeamData, m: float, g: float, v: float, modes: int, t: np.ndarray,
                substeps: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Modal coordinates q(t) (len(t), modes) and contact force f(t) [N] for a mass m rigidly riding
    the deck at speed v > 0, entering at t = 0.

    On the deck (0 < v t < l), with phi = phi(v t) and the wheel acceleration
    u_w'' = phi^T q'' + 2 v phi'^T q' + v^2 phi''^T q, the contact force f = m (g - u_w'') loads the
    modes: (I + m phi phi^T) q'' + 2 m v phi phi'^T q' + (Omega^2 + m v^2 phi phi''^T) q = m g phi.
    Off the deck q'' + Omega^2 q = 0 and f = 0. The beam starts at rest and unloaded. Classical RK4
    with `substeps` steps per interval of t, each interval split at entry and exit (where the
    coefficients jump) so that RK4 keeps its fourth order.
    """
    j = np.arange(1, modes + 1, dtype=float)
    w2 = beam.omega(j) ** 2
    L = beam.length

    def accel(time, q, dq):
        """(q'', f) at `time` (on the deck for 0 < v t < l)."""
        z = v * time
        if not 0.0 < z < L:
            return -w2 * q, 0.0
        ph, dph, ddph = beam.phi(j, z)[0], beam.dphi(j, z)[0], beam.ddphi(j, z)[0]
        convective = 2 * v * (dph @ dq) + v * v * (ddph @ q)
        M = np.eye(modes) + m * np.outer(ph, ph)
        ddq = np.linalg.solve(M, m * g * ph - w2 * q - m * ph * convective)
        return ddq, m * (g - (ph @ ddq + convective))

    def rhs(time, y):
        return np.concatenate([y[modes:], accel(time, y[:modes], y[modes:])[0]])

    y = np.zeros(2 * modes)
    q_out = np.zeros((t.size, modes))
    f_out = np.zeros(t.size)
    f_out[0] = accel(t[0], y[:modes], y[modes:])[1]
    crossing = (0.0, L / v)
    for i in range(1, t.size):
        y = rk4_across(rhs, y, t[i - 1], t[i], crossing, substeps)
        q_out[i] = y[:modes]
        f_out[i] = accel(t[i], y[:modes], y[modes:])[1]
    return q_out, f_out
