"""Verification families of the numerics: energy conservation and formulation equivalence (the
convergence orders and mirror symmetry are in numerics_convergence.py).

The truths here are laws rather than closed forms: a conserved quadratic energy written from the
physical variables (mode shapes and frequencies typed in again, not taken from the assembly), the
vanishing of the absolute/relative difference at the integrator's order, the order itself, and
the mirror image u(z, t) -> u(l_b - z, t) of a mirrored scenario.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...engines.assembly import System
from ...engines.common import Kinematics
from ...model import Analysis, Oscillator, Scenario, TimeLaw
from ...outputs.results import Result
from .cases import G, paper_beam, truth_beam
from .harness import Context, family, figure

EPS = float(np.finfo(float).eps)


def _common(ta: np.ndarray, tb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the nodes of grid a that are also nodes of grid b (the uniform nodes t_0 + n dt)."""
    ib = np.clip(np.searchsorted(tb, ta), 0, tb.size - 1)
    ok = np.abs(tb[ib] - ta) < 1e-9
    return np.flatnonzero(ok), ib[ok]


def max_difference(a: np.ndarray, ta: np.ndarray, b: np.ndarray, tb: np.ndarray) -> float:
    """The largest |a - b| over the nodes the grids ta and tb share."""
    i, j = _common(ta, tb)
    return float(np.max(np.abs(a[i] - b[j])))


# ================================================================================================
def physical_energy(res: Result) -> tuple[np.ndarray, float]:
    """E(t) of beam + standing oscillators from the physical variables, and the largest term.

    E = sum m u_a'^2 / 2 + |q_b'|^2 / 2 + q_b^T Omega^2 q_b / 2 + sum k (u_a - u_w)^2 / 2
        - sum m g u_w - p_s^T q_b,
    u_a: absolute displacement of the mass from its static position on rigid ground, u_w = phi(z)^T q_b
    (Eqs. 7-9 and 28). The spring energy about the sagged position plus the gravity of the mass reduce to
    the two oscillator terms up to a constant. Mode shapes, frequencies and the self-weight modal load
    p_s,j = rho A g sqrt(2 / (rho A l)) l (1 - cos j pi) / (j pi) are computed here, not by movosc.
    """
    s = res.scenario
    tb = truth_beam(s.beam)
    nv, nb = len(s.oscillators), s.n_modes
    j = np.arange(1, nb + 1, dtype=float)
    w2 = tb.omega(j) ** 2
    L, g = tb.length, s.analysis.gravity
    ps = (tb.rhoA * g * math.sqrt(2 / (tb.rhoA * L)) * L / (j * math.pi) * (1 - np.cos(j * math.pi))
          if s.beam.self_weight else np.zeros(nb))
    X, V = res.trajectory.x, res.trajectory.v
    q, dq = X[:, nv:], V[:, nv:]
    terms = [0.5 * np.sum(dq ** 2, 1), 0.5 * (q ** 2) @ w2, -(q @ ps)]
    for i, o in enumerate(s.oscillators):
        ph = tb.phi(j, o.law.anchor(L))[0]
        uw, duw = q @ ph, dq @ ph
        sq = 1.0   # movosc's vehicle coordinates are physical (m)
        if res.formulation == "absolute":
            ua, dua = X[:, i] / sq, V[:, i] / sq
        else:  # relative: u_v includes the static sag (Eq. 28)
            ua, dua = uw + X[:, i] / sq - o.mass * g / o.stiffness, duw + V[:, i] / sq
        terms += [0.5 * o.mass * dua ** 2, 0.5 * o.stiffness * (ua - uw) ** 2, -o.mass * g * uw]
    E = np.sum(terms, axis=0)
    return E, float(max(np.max(np.abs(x)) for x in terms))


def dissipation(res: Result) -> np.ndarray:
    """h_n D(v_n+1/2) per step: the trapezoidal-rule dissipated work, D = sum c (u_a' - u_w')^2 + sum 2 zeta omega_j q_j'^2.

    For a linear time-invariant system average-acceleration Newmark satisfies E_n+1 - E_n = -h D(mean
    velocity) exactly, so E_n + sum of these = E_0 to round-off.
    """
    s = res.scenario
    tb = truth_beam(s.beam)
    nv, nb = len(s.oscillators), s.n_modes
    j = np.arange(1, nb + 1, dtype=float)
    w = tb.omega(j)
    V = 0.5 * (res.trajectory.v[1:] + res.trajectory.v[:-1])
    dq = V[:, nv:]
    D = 2 * s.beam.damping_ratio * (dq ** 2) @ w
    for i, o in enumerate(s.oscillators):
        duw = dq @ tb.phi(j, o.law.anchor(tb.length))[0]
        rel = V[:, i] - (duw if res.formulation == "absolute" else 0.0)
        D = D + o.damping * rel ** 2
    return np.diff(res.t) * D


def eq24_stiffness(scenario: Scenario) -> np.ndarray:
    """Eq. (24b) for standing oscillators (z' = 0, so L_vb = 0), built from the beam theory directly."""
    tb = truth_beam(scenario.beam)
    nv, nb = len(scenario.oscillators), scenario.n_modes
    j = np.arange(1, nb + 1, dtype=float)
    m = np.array([o.mass for o in scenario.oscillators])
    k = np.array([o.stiffness for o in scenario.oscillators])
    Phi = np.array([tb.phi(j, o.law.anchor(tb.length))[0] for o in scenario.oscillators]).T  # nb x nv
    K = np.zeros((nv + nb, nv + nb))
    K[:nv, :nv] = np.diag(k / m)
    K_vb = (k[:, None] * Phi.T)  # K_v X_v Phi^T with X_v = 1 on the deck
    K[:nv, nv:] = -K_vb / np.sqrt(m)[:, None]
    K[nv:, :nv] = K[:nv, nv:].T
    K[nv:, nv:] = np.diag(tb.omega(j) ** 2) + Phi @ K_vb
    return K


def released(s: Scenario, formulation: str) -> tuple[np.ndarray, np.ndarray]:
    """The paper's initial state (Eqs. 26 / 49): beam in its self-weight state, masses at their static position on
    rigid ground; not the coupled equilibrium movosc starts in, so that standing oscillators vibrate."""
    sysm = System(s, formulation)
    x = np.zeros(sysm.n)
    x[sysm.n_y:] = sysm.static_modal()
    if formulation == "relative":
        x[:sysm.n_y] = [c.params["F_c"] / c.params["k_c"] for c in sysm.contacts]
    return x, np.zeros_like(x)


@family("energy", "Energy: conservation without damping, monotone decay with damping")
def energy(ctx: Context) -> None:
    beam0 = paper_beam(0.0, self_weight=True)
    tb = truth_beam(beam0)
    T1 = 1 / tb.f1
    periods = 20 if not ctx.fast else 5
    h = T1 / 300  # 12 steps per period of mode 5 (movosc advises at least 10)
    L = beam0.length

    def standing(damped: bool) -> Scenario:
        beam = paper_beam(0.02 if damped else 0.0, self_weight=True)
        # near the supports, where the self-weight sag under the wheel is smaller than the spring's
        # static compression: the released springs stay in compression (no contact loss)
        oscs = (Oscillator(9840.0, 7.07e6, 5.28e4 if damped else 0.0, TimeLaw(0.0, 0.0, 0.0, 0.2 * L)),
                Oscillator(3280.0, 6.54e6, 1.46e4 if damped else 0.0, TimeLaw(0.0, 0.0, 0.0, 0.08 * L)))
        return Scenario(beam, oscs, Analysis(modes=5, t_start=0.0, t_end=periods * T1, dt=h, gravity=G))

    s0 = standing(False)
    sys0 = System(s0, "absolute")
    k = np.array(sys0.matrices(**Kinematics(sys0, "none", None).inputs(0.0, 1.0))["k"])
    sqm = np.concatenate([np.sqrt([o.mass for o in s0.oscillators]), np.ones(s0.n_modes)])
    k = k / np.outer(sqm, sqm)        # normalised as in Eq. (24b): q_v = sqrt(m) u
    ctx.at_most("assembled absolute k at rest is symmetric: max |k − kᵀ| / max |k|",
                float(np.max(np.abs(k - k.T)) / np.max(np.abs(k))), 16 * EPS, "0")
    k24 = eq24_stiffness(s0)
    ctx.at_most("assembled k equals Eq. (24b) written from the beam theory: max |Δk| / max |k|",
                float(np.max(np.abs(k - k24)) / np.max(np.abs(k24))), 1e3 * EPS, "Eq. (24b)")
    hist = {}
    for formulation in ("absolute", "relative"):
        res = ctx.simulate(s0, formulation, initial=released(s0, formulation))
        E, scale = physical_energy(res)
        n = res.t.size - 1
        drift = float(np.max(np.abs(E - E[0]))) / scale
        ctx.at_most(f"{formulation}, ζ = 0, c_v = 0, oscillators at rest on the deck: max |E − E₀| / largest term",
                    drift, n * EPS, "0 (conserved)")
        hist[formulation] = (res.t, (E - E[0]) / scale)
    s1 = standing(True)
    for formulation in ("absolute", "relative"):
        res = ctx.simulate(s1, formulation, initial=released(s1, formulation))
        E, scale = physical_energy(res)
        W = dissipation(res)
        n = res.t.size - 1
        dE = np.diff(E) / scale
        ctx.at_most(f"{formulation}, damped (ζ_b = 0.02, paper c_v): largest energy increase in one step / largest term",
                    float(max(dE.max(), 0.0)), 16 * EPS, "≤ 0 (monotone decrease)")
        bal = E[1:] - E[0] + np.cumsum(W)
        ctx.at_most(f"{formulation}, damped: energy balance E_n − E₀ + Σ h D(v̄) / largest term",
                    float(np.max(np.abs(bal))) / scale, n * EPS, "0")
        if formulation == "absolute":
            damped = (res.t, E, W, scale, float(E[0] - E[-1]))
    if ctx.figures:
        fig, ax = figure(1, 2, width=11, height=3.8)
        a = ax[0, 0]
        for form, st in (("absolute", "C0-"), ("relative", "C1--")):
            t, e = hist[form]
            a.semilogy(t / T1, np.maximum.accumulate(np.abs(e)) + 1e-18, st, lw=1.2, label=f"{form} (running max)")
        a.axhline((len(t) - 1) * EPS, color="C3", ls="--", lw=0.8, label="tolerance N ε")
        a.set_ylim(1e-18, 1e-10)
        a.set_xlabel("t / T₁")
        a.set_ylabel("|E − E₀| / largest energy term")
        a.set_title("undamped: conserved to round-off")
        a.legend(fontsize=8)
        a = ax[0, 1]
        t, E, W, scale, lost = damped
        a.plot(t / T1, (E - E[0]) / scale, "C0-", lw=1.2, label="E − E₀ (physical energy)")
        a.plot(t[1:] / T1, -np.cumsum(W) / scale, "k:", lw=1.5, label="− dissipated work Σ h D(v̄)")
        a.set_xlabel("t / T₁")
        a.set_ylabel("/ largest energy term")
        a.set_title("damped: monotone decrease, equal to the dissipated work")
        a.legend(fontsize=8)
        fig.suptitle("two oscillators released on the deck (self-weight on, 5 modes, Δt = T₁/300)", fontsize=10)
        fig.tight_layout()
        ctx.save(fig, "energy")
    ctx.note(f"""
**Setup.** The paper's beam with its self-weight, 5 modes, both oscillators of the paper standing on the deck
(speed 0, at 0.2 l_b and 0.08 l_b, where the springs stay in compression), released from the initial state
of Eq. (26) — beam in its self-weight state, masses in their static position on rigid ground — so that they
settle onto the deck and vibrate. {periods} T₁ at Δt = T₁/300. With zero speed the matrices are constant, and for c = 0 the system is
conservative.

**Truth.** The energy written from the physical variables with mode shapes, frequencies and the
self-weight modal load typed in again: E = Σ ½ m u̇_a² + ½|q̇_b|² + ½ q_bᵀΩ²q_b + Σ ½ k (u_a − u_w)² − Σ m g u_w
− p_sᵀq_b; in normalised absolute coordinates it is ½vᵀv + ½xᵀk x − pᵀx, so it requires k to be symmetric at
rest (row 1) and equal to Eq. (24b) (row 2). Average-acceleration Newmark conserves this quadratic energy of a
linear time-invariant system exactly, and with damping it satisfies E_(n+1) − E_n = −h D(v̄) exactly, with
v̄ the mean velocity of the step, so E falls monotonically by the trapezoidal dissipated work.

**Tolerances.** Round-off only: one ulp of the largest energy term per step, accumulated linearly over the
N steps (N ε); per step 16 ε; the matrix identities 16 ε and 1000 ε (sums of products of O(1) terms).
The energy lost in the damped case is {damped[4] / damped[3]:.3f} of the largest term — the balance is not trivially small.
""")


# ================================================================================================
def equivalence_scenarios(fast: bool) -> dict[str, Scenario]:
    pap = Scenario.paper_example()
    beam = pap.beam
    a = Analysis(modes=5, t_start=-0.05, t_end=1.8)
    out = {
        "several on the deck (stream of 4)": Scenario.from_dict(
            {"beam": pap.to_dict()["beam"], "analysis": dict(modes=5, t_start=-0.05, t_end=1.2 if fast else 1.6),
             "stream": [dict(count=4, spacing=9.0, speed=30.0, mass=3280.0, stiffness=6.54e6, damping=1.46e4)]}),
    }
    if fast:
        return out
    return {
        "constant speeds (paper example)": pap,
        "accelerating (15 m/s, +4 m/s²)": Scenario(beam, (Oscillator(9840.0, 7.07e6, 5.28e4, TimeLaw(0.0, 15.0, 4.0)),), a),
        "braking to a stop on the deck (25 m/s, −12 m/s²)": Scenario(
            beam, (Oscillator(9840.0, 7.07e6, 5.28e4, TimeLaw(0.0, 25.0, -12.0)),), dataclasses.replace(a, t_end=2.6)),
        **out,
    }


@family("equivalence", "Formulation equivalence: absolute vs relative with exact jumps")
def equivalence(ctx: Context) -> None:
    rows = []
    figdata = None
    for name, s in equivalence_scenarios(ctx.fast).items():
        # the paper example at its own step (shared with the convergence family), the others at 2 x auto
        h = s.dt * (1 if name.startswith("constant") else 2)
        runs = {(f, k): ctx.simulate(s.replace(dt=h / k), f) for f in ("absolute", "relative") for k in (1, 2)}
        a1, a2, r1, r2 = runs[("absolute", 1)], runs[("absolute", 2)], runs[("relative", 1)], runs[("relative", 2)]
        for q, get in (("u(l/2)", lambda r: r.u_mid), ("forces", lambda r: r.forces)):
            scale = float(np.max(np.abs(get(a2))))
            d1 = float(np.max(np.abs(get(a1) - get(r1)))) / scale
            d2 = float(np.max(np.abs(get(a2) - get(r2)))) / scale
            # Richardson: the error of the h/2 solution is |u_h - u_h/2| / 3 for a second-order scheme
            ea = max_difference(get(a1), a1.t, get(a2), a2.t) / 3 / scale
            er = max_difference(get(r1), r1.t, get(r2), r2.t) / 3 / scale
            ctx.at_most(f"{name}: max |{q} abs − rel| at Δt/2, relative to max", d2, ea + er,
                        "≤ sum of the two discretisation errors")
            p = math.log2(d1 / d2) if d2 > 0 else math.inf
            ctx.within(f"{name}: the abs − rel difference of {q} shrinks like Δt² (observed order)", p, 1.7, 2.3, "2")
            rows.append((name, q, d1, d2, ea, er, p))
        if figdata is None or name.startswith("constant"):
            figdata = (name, a1, r1, a2, r2)
    if ctx.figures:
        name, a1, r1, a2, r2 = figdata
        s = a1.scenario
        fig, ax = figure(2, 1, height=3.4)
        a = ax[0, 0]
        for i in range(a1.n_v):
            a.plot(a1.t, 1e-3 * a1.forces[:, i], f"C{i}-", lw=1.2, label=f"f_{i + 1} absolute")
            a.plot(r1.t[::8], 1e-3 * r1.forces[::8, i], f"C{i}o", ms=2.5, mfc="none", label=f"f_{i + 1} relative (exact jumps)")
        for t, *_ in s.crossings():
            a.axvline(t, color="0.8", lw=0.8, zorder=0)
        a.set_ylabel("f [kN]")
        a.set_title(f"{name}: interaction forces in both formulations (grey: crossings)")
        a.legend(fontsize=8, ncol=2)
        a = ax[1, 0]
        for (ra, rr, lab, st) in ((a1, r1, "Δt", "C0-"), (a2, r2, "Δt/2", "C1-")):
            a.semilogy(ra.t, np.max(np.abs(ra.forces - rr.forces), axis=1) + 1e-9, st, lw=0.8,
                       label=f"max_i |f_i abs − f_i rel|, {lab}")
        a.set_xlabel("t [s]")
        a.set_ylabel("[N]")
        a.legend(fontsize=8)
        fig.tight_layout()
        ctx.save(fig, "equivalence")
    table = ["| scenario | quantity | diff at Δt | diff at Δt/2 | err abs (Δt/2) | err rel (Δt/2) | order |",
             "|---|---|---|---|---|---|---|"]
    table += [f"| {n} | {q} | {d1:.2e} | {d2:.2e} | {ea:.2e} | {er:.2e} | {p:.2f} |" for n, q, d1, d2, ea, er, p in rows]
    ctx.note("""
**Setup.** The paper's beam (self-weight on, ζ_b = 0.02, 5 modes); steps Δt and Δt/2 with Δt = π/(10 ω₅) for the
paper example and 2π/(10 ω₅) for the others:
the paper example (two oscillators, constant speeds), one oscillator accelerating through the span, one braking to
a stop on the deck (its stop instant is a grid node), and a stream of four with three on the deck at once.

**Truth.** Both formulations are exact transformations of one another (Appendix, Eqs. A.3–A.9; the exact jump
conditions of Section 4 replace the Dirac impulses), so their discrete solutions must converge to the same
function: the difference has to vanish at the order of the integrator and lie within the sum of the two
discretisation errors, each estimated by Richardson from Δt and Δt/2 (|u_Δt − u_Δt/2| / 3). Both sides are
compared at every node, crossing nodes included (right limits).

**What it catches.** Run on the code before commit c359497, this family failed: at the paper's exit of
oscillator 2, z(t) evaluated at the crossing instant is 27.499999999999996 m, so the one-sided limit was not
selected and the absolute formulation lost the force jump of Eq. (D.4) (965 N); the force difference stayed at
9e-3 of the maximum for every Δt instead of shrinking. With positions snapped onto the supports (engines/reference.py,
results.py) the difference is now 3–4 orders below either formulation's own error.
""")
    ctx.note("\n".join(table))
