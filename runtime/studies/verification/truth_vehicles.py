"""Independent truths for vehicles: rigid-body statics and a separate integrator of a sprung mass on a
rigid wheel, written from the mechanics, never from movosc.

Nothing here imports the vehicle models, the assembly or the engines (mode shapes and frequencies
come from truth.BeamData, typed in again from the beam theory).

- `axle_loads`: the static axle loads of a rigid body on n axles, each a suspension spring in
  series with a tyre spring under an unsprung mass (two axles: the lever rule, whatever the springs;
  more axles: statically indeterminate, solved as a rigid body on elastic supports).
- `rail_car_wheel_loads`: the static wheelset loads of a symmetric two-bogie car (the lever rule on
  the car body, then on each bogie).
- `sprung_mass_on_rigid_wheel`: the k_tyre -> infinity limit of a quarter car crossing a simply
  supported beam: the unsprung mass rides the deck (a moving mass, convective acceleration
  included) and carries a sprung mass on a spring-dashpot; classical RK4.

Units SI; displacements positive downward; offsets along the vehicle, forward positive.
"""

from __future__ import annotations

import numpy as np

from .truth import BeamData, rk4_across


def lever_rule(weight: float, front: float, rear: float) -> tuple[float, float]:
    """Shares of a weight [N] acting at 0 carried by supports at `front` > 0 > `rear` [m]:
    (W (-rear) / (front - rear), W front / (front - rear))."""
    span = front - rear
    return weight * (-rear) / span, weight * front / span


def axle_loads(body_mass: float, g: float, offsets, suspension, tyre, unsprung) -> np.ndarray:
    """Static axle loads [N] of a rigid body (centre of mass at offset 0) on axles at `offsets` [m].

    Per axle i the suspension force is S_i = k_s,i (y + x_i theta - y_u,i) and the tyre carries
    F_i = k_t,i y_u,i = S_i + m_u,i g. Eliminating y_u,i: S_i = k_i (y + x_i theta) - k_i m_u,i g / k_t,i
    with the series stiffness k_i = k_s,i k_t,i / (k_s,i + k_t,i); the body's equilibrium
    sum S_i = m g, sum S_i x_i = 0 gives (y, theta), a 2 x 2 solve. With two axles the result is the
    lever rule whatever the stiffnesses (statically determinate).
    """
    x = np.asarray(offsets, dtype=float)
    ks, kt, mu = (np.asarray(a, dtype=float) for a in (suspension, tyre, unsprung))
    k = ks * kt / (ks + kt)
    pre = k * mu * g / kt
    A = np.array([[k.sum(), (k * x).sum()], [(k * x).sum(), (k * x * x).sum()]])
    rhs = np.array([body_mass * g + pre.sum(), (pre * x).sum()])
    y, theta = np.linalg.solve(A, rhs)
    return k * (y + x * theta) - pre + mu * g


def rail_car_wheel_loads(body_mass: float, bogie_mass: float, wheelset_mass: float, g: float) -> np.ndarray:
    """Static load of each of the four wheelsets [N]: (m_body / 4 + m_bogie / 2 + m_wheelset) g.

    The car body rests on two secondary suspensions at equal distances from its centre of mass (half
    its weight each), each bogie on two primary suspensions at equal distances from its centre: the
    structure is statically determinate, so the loads hold on any deck, deflected or not.
    """
    return np.full(4, (body_mass / 4 + bogie_mass / 2 + wheelset_mass) * g)


def sprung_mass_on_rigid_wheel(beam: BeamData, sprung_mass: float, stiffness: float, damping: float,
                               wheel_mass: float, g: float, v: float, modes: int, t: np.ndarray,
                               zeta: float = 0.0, substeps: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Modal coordinates q(t) (len(t), modes), contact force f(t) [N] and the sprung mass's
    displacement y(t) [m] from its static position, for a quarter car with a rigid tyre entering the
    unloaded beam at rest at t = 0 with speed v > 0.

    On the deck (0 < v t < l; phi at z = v t): the wheel follows the deck, w = phi^T q,
    w' = phi^T q' + v phi'^T q, w'' = phi^T q'' + 2 v phi'^T q' + v^2 phi''^T q. The suspension force
    S = k (y - w) + c (y' - w') acts on the sprung mass, m_s y'' = -S, and with the preload m_s g on
    the wheel; the wheel's equation gives the contact force f = (m_s + m_w) g + S - m_w w''. The modes:
    q'' + 2 zeta omega q' + Omega^2 q = phi f, i.e.
        (I + m_w phi phi^T) q'' = phi ((m_s + m_w) g + S - m_w (2 v phi'^T q' + v^2 phi''^T q))
                                  - 2 zeta omega q' - Omega^2 q.
    Before entry the vehicle rests on rigid ground (y = 0, f is not on the deck and reported as 0).
    Classical RK4 with `substeps` steps per interval of t, split at entry and exit.
    """
    j = np.arange(1, modes + 1, dtype=float)
    w = beam.omega(j)
    w2, L, n = w * w, beam.length, modes
    ms, k, c, mw = sprung_mass, stiffness, damping, wheel_mass

    def rates(time: float, y: np.ndarray) -> tuple[np.ndarray, float]:
        q, dq, ys, dys = y[:n], y[n:2 * n], y[2 * n], y[2 * n + 1]
        z = v * time
        if not 0.0 < z < L:
            return np.concatenate([dq, -w2 * q - 2 * zeta * w * dq, [dys, -(k * ys + c * dys) / ms]]), 0.0
        ph, dph, ddph = beam.phi(j, z)[0], beam.dphi(j, z)[0], beam.ddphi(j, z)[0]
        u, du = ph @ q, ph @ dq + v * (dph @ q)
        S = k * (ys - u) + c * (dys - du)
        convective = 2 * v * (dph @ dq) + v * v * (ddph @ q)
        M = np.eye(n) + mw * np.outer(ph, ph)
        ddq = np.linalg.solve(M, ph * ((ms + mw) * g + S - mw * convective) - 2 * zeta * w * dq - w2 * q)
        f = (ms + mw) * g + S - mw * (ph @ ddq + convective)
        return np.concatenate([dq, ddq, [dys, -S / ms]]), f

    y = np.zeros(2 * n + 2)
    Q, F, Y = np.zeros((t.size, n)), np.zeros(t.size), np.zeros(t.size)
    F[0] = rates(t[0], y)[1]
    crossings = (0.0, L / v)
    for i in range(1, t.size):
        a, b = t[i - 1], t[i]
        y = rk4_across(lambda s, y_: rates(s, y_)[0], y, a, b, crossings, substeps)
        Q[i], Y[i] = y[:n], y[2 * n]
        F[i] = rates(b - 1e-9 * (b - a), y)[1]      # the left limit at an exit node
    return Q, F, Y
