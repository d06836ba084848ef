"""Verification families of the numerics, continued: observed convergence orders (time step, Gaussian
width σ, number of modes) and mirror symmetry (a mirrored scenario gives the mirrored response).

The truths are laws, as in numerics.py: the order itself, and the mirror image u(z, t) ->
u(l_b - z, t); the scenarios and the comparison on common nodes are numerics.py's.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...engines import grid as grid_mod
from ...engines import reference
from ...engines.assembly import System
from ...model import Scenario, TimeLaw
from ...outputs.results import Result
from .harness import Context, family, figure, observed_order
from .numerics import EPS, equivalence_scenarios, max_difference


def unaligned(ctx: Context, s: Scenario, formulation: str) -> Result:
    """The reference engine on a grid without event nodes (grid.build(..., align=False))."""
    a = s.analysis
    system = System(s, formulation)
    g = grid_mod.build(a.t_start, a.t_end, s.dt, s.crossings(), align=False, instants=s.rest_instants())
    tr = reference.integrate(system, g, "exact", None, a.newmark_beta, a.newmark_gamma)
    ctx.simulations += 1
    ctx.steps += tr.t.size - 1
    return Result(s, formulation, "exact", None, system, tr, "reference")


@family("convergence", "Convergence: time step, Gaussian width σ, number of modes")
def convergence(ctx: Context) -> None:
    pap = Scenario.paper_example()
    h0 = pap.dt
    # ---- time step
    hs = [4 * h0, 2 * h0, h0, h0 / 2] if not ctx.fast else [4 * h0, 2 * h0, h0]
    orders = {}
    curves = {}
    for label in ("aligned", "unaligned"):
        for f in ("absolute", "relative"):
            if ctx.fast and label == "unaligned" and f == "absolute":
                continue
            runs = [ctx.simulate(pap.replace(dt=h), f) if label == "aligned" else unaligned(ctx, pap.replace(dt=h), f)
                    for h in hs]
            for q, get in (("u(l/2)", lambda r: r.u_mid), ("forces", lambda r: r.forces)):
                scale = float(np.max(np.abs(get(runs[-1]))))
                e = [max_difference(get(A), A.t, get(B), B.t) / scale for A, B in zip(runs[:-1], runs[1:])]
                p = math.log2(e[-2] / e[-1])  # the two finest pairs
                orders[(label, f, q)] = p
                curves[(label, f, q)] = e
                if label == "aligned":
                    ctx.within(f"Δt order, event-aligned grid, {f}, {q} (self-convergence, finest three steps)", p,
                               1.8, 2.2, "2")
                else:
                    ctx.within(f"Δt order without event nodes (align=False), {f}, {q}", p, 0.5, 1.5,
                               "1 (jump inside a step)")
    # ---- Gaussian width
    s = pap.replace(t_start=-0.3, t_end=1.5)
    sigmas = [0.04, 0.02, 0.01, 0.005] if not ctx.fast else [0.02, 0.01]
    ex = ctx.simulate(s, "relative", "exact")
    du, df = [], []
    for sig in sigmas:
        g = ctx.simulate(s, "relative", "gauss", sig)
        away = np.ones(ex.t.size, bool)
        for t, i, zs, d in s.crossings():
            away &= np.abs(ex.t - t) > 6 * sig * s.beam.length / abs(s.oscillators[i].law.speed)
        du.append(float(np.max(np.abs(g.u_mid - ex.u_mid)) / np.max(np.abs(ex.u_mid))))
        df.append(float(np.max(np.abs(g.forces - ex.forces)[away]) / np.max(np.abs(ex.forces))))
    p_su = math.log2(du[-2] / du[-1])
    p_sf = math.log2(df[-2] / df[-1])
    ctx.within(f"σ order of the Gaussian impulses vs exact jumps, u(l/2), σ/l_b = {sigmas[-2]:g} → {sigmas[-1]:g}",
               p_su, 1.8, 2.2, "2 (symmetric kernel)")
    ctx.within("σ order, interaction forces beyond ±6σ/ż of the crossings, same σ", p_sf, 1.5, 2.5,
               "2 (pre-asymptotic)")
    # ---- modes
    hm = 2 * h0
    sm = pap.replace(dt=hm)
    nref = 32 if not ctx.fast else 16
    ns = [1, 2, 3, 4, 6, 8, 12, 16] if not ctx.fast else [2, 4, 8]
    ref = ctx.simulate(sm.replace(modes=nref))
    eu, ef = [], []
    for n in ns:
        r = ctx.simulate(sm.replace(modes=n))
        eu.append(float(np.max(np.abs(r.u_mid - ref.u_mid)) / np.max(np.abs(ref.u_mid))))
        ef.append(np.max(np.abs(r.forces - ref.forces), axis=0) / np.max(np.abs(ref.forces), axis=0))
    ef = np.array(ef)
    fit = [i for i, n in enumerate(ns) if n >= 4]
    p_mu = -observed_order(np.array(ns)[fit], np.array(eu)[fit])
    p_mf = [-observed_order(np.array(ns)[fit], ef[fit, i]) for i in range(ef.shape[1])]
    ctx.within(f"modes: order of u(l/2) in n_b (fit n_b ∈ [4, {ns[-1]}], reference {nref} modes)", p_mu, 2.5, 3.5,
               "3 (tail Σ j⁻⁴)")
    worse = [bool(np.all(ef[k] >= eu[k])) for k in range(len(ns)) if ns[k] >= 3]
    ctx.holds("modes: the interaction forces converge more slowly than the deflection (larger error at every n_b ≥ 3)",
              all(worse), "f error ≥ u error",
              "ratio f/u " + ", ".join(f"{ef[k].max() / eu[k]:.1f}" for k in range(len(ns)) if ns[k] >= 3)
              + "; orders " + ", ".join(f"{p:.2f}" for p in p_mf))
    if ctx.figures:
        import matplotlib.ticker

        fig, ax = figure(2, 2, width=11, height=3.8)
        hh = np.array(hs[:-1])
        for a, q in ((ax[0, 0], "u(l/2)"), (ax[0, 1], "forces")):
            for (label, f, qq), e in curves.items():
                if qq != q:
                    continue
                st = ("-" if label == "aligned" else "--") + ("o" if f == "absolute" else "s")
                color = {("aligned", "absolute"): "C0", ("aligned", "relative"): "C2",
                         ("unaligned", "absolute"): "C3", ("unaligned", "relative"): "C1"}[(label, f)]
                a.loglog(hh, e, st, color=color, label=f"{label}, {f}: p = {orders[(label, f, q)]:.2f}")
            ref = curves[("aligned", "absolute", q)]
            a.loglog(hh, ref[-1] * (hh / hh[-1]) ** 2, "k:", lw=0.8, label="∝ Δt²")
            un = curves.get(("unaligned", "relative", q))
            if un is not None:
                a.loglog(hh, un[-1] * (hh / hh[-1]), "k-.", lw=0.8, label="∝ Δt")
            a.set_xlabel("Δt [s]")
            a.set_ylabel("max |x_Δt − x_Δt/2| / max |x|")
            a.set_title(f"time step, {q} (paper example; dashed: grid without event nodes)")
            a.legend(fontsize=7.5)
        a = ax[1, 0]
        a.loglog(sigmas, du, "C0o-", label=f"u(l/2): p = {p_su:.2f}")
        a.loglog(sigmas, df, "C3s-", label=f"forces beyond ±6σ/ż of the crossings: p = {p_sf:.2f}")
        sg = np.array(sigmas)
        a.loglog(sg, du[-1] * (sg / sg[-1]) ** 2, "k:", lw=0.8, label="∝ σ²")
        a.set_xticks(sigmas, [f"{x:g}" for x in sigmas])
        a.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        a.set_xlabel("σ / l_b")
        a.set_ylabel("max |gauss − exact| / max")
        a.set_title("Gaussian impulses (Eq. 51) → exact jumps, relative formulation")
        a.legend(fontsize=8)
        a = ax[1, 1]
        a.loglog(ns, eu, "C0o-", label=f"u(l/2): p = {p_mu:.2f}")
        for i in range(ef.shape[1]):
            a.loglog(ns, ef[:, i], f"C{3 + i}s-", label=f"f_{i + 1}: p = {p_mf[i]:.2f}")
        nn = np.array(ns, float)
        a.loglog(nn, eu[-1] * (nn / nn[-1]) ** -3, "k:", lw=0.8, label="∝ n_b⁻³")
        a.set_xticks(ns, [str(n) for n in ns])
        a.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        a.set_xlabel("number of modes n_b")
        a.set_ylabel(f"max |x(n_b) − x({nref})| / max |x|")
        a.set_title(f"modal truncation (reference {nref} modes; p fitted on n_b ≥ 4)")
        a.legend(fontsize=8)
        fig.tight_layout()
        ctx.save(fig, "convergence")
    ctx.note(f"""
**Setup.** The paper example. Time step: Δt = {", ".join(f"{h:.3g}" for h in hs)} s; the observed order is
log₂(|u_Δt − u_Δt/2| / |u_Δt/2 − u_Δt/4|) for the three finest steps, over the common nodes, for the midspan deflection and the forces,
with the crossings as grid nodes (movosc's grid) and without (grid.build(..., align=False), the reference
engine called directly). σ: the relative formulation with Gaussian impulses (Eq. 51) against exact jumps on
the same grid, from t = −0.3 s so that the tail of the first pulse is inside the run (Section 4d), Δt =
π/(10 ω₅) (τ = σ/ż ≥ 8 Δt for the smallest σ). Modes: n_b = {ns[0]}…{ns[-1]} against {nref} modes at
Δt = {hm:.3g} s.

**Expectations.** Average acceleration is second order when the coefficients are smooth within each step:
with the entry/exit instants as nodes the order must be 2; without them the window jump falls inside a step
and the local error is O(Δt) per crossing, so the order drops to about 1 (the absolute formulation, whose
states are continuous, is still mixing its second-order part in at these steps). A Gaussian of width σ
spreads each jump over ±3σ/ż; being even it has no first moment, so the error is O(σ²). Modal truncation:
the deflection under a point load converges like the tail Σ j⁻⁴, i.e. n_b⁻³. The interaction force depends
on the wheel's displacement and velocity under the load, which converge at the same rate with these soft
suspensions, but its error is several times larger at every n_b — it converges more slowly in level; for a
stiff suspension the force involves u'' under the wheel (Σ j⁻², n_b⁻¹) — see the k → ∞ rows of the limits
section, where the force only converges once ω_v exceeds the highest retained beam frequency.
Ranges for the orders: ±0.2 about the theoretical value where asymptotic, [0.5, 1.5] for the first-order
case, [1.5, 2.5] for the forces at these σ (still pre-asymptotic: 1.35 → 1.9 → 1.75 over the pairs).

movosc warns about the coarsest steps of the Δt study (5 steps per period of mode 5 at 4 π/(10 ω₅); the
orders use the three finest) and about the modal study, where n_b up to {nref} shares one Δt: there the high
modes are far from resolved in time, which is why that study compares truncations at a fixed Δt rather than
claiming time accuracy for them (they respond quasi-statically, which average acceleration reproduces).
""")


# ================================================================================================
def mirrored(s: Scenario) -> Scenario:
    """The mirror image about midspan: each oscillator enters at z = l_b at the same instant, with the
    opposite speed and acceleration, so that z'(t) = l_b - z(t)."""
    oscs = []
    for o in s.oscillators:
        law = o.law
        pos = None if law.position is None else s.beam.length - law.position
        oscs.append(dataclasses.replace(o, law=TimeLaw(law.entry_time, -law.speed, -law.acceleration, pos)))
    return dataclasses.replace(s, vehicles=tuple(oscs), title=(s.title + " (mirrored)").strip())


@family("symmetry", "Mirror symmetry: a mirrored scenario gives the mirrored response")
def symmetry(ctx: Context) -> None:
    pap = Scenario.paper_example()
    L = pap.beam.length
    cases = {"paper example": pap}
    if not ctx.fast:  # the accelerating case of the equivalence family, at the step it ran there
        key = "accelerating (15 m/s, +4 m/s²)"
        acc = equivalence_scenarios(False)[key]
        cases[key] = acc.replace(dt=2 * acc.dt)
    keep = None
    for name, s in cases.items():
        for f in ("absolute", "relative"):
            a = ctx.simulate(s, f)
            b = ctx.simulate(mirrored(s), f)
            n = a.t.size - 1
            tol = n * EPS
            sgn = (-1.0) ** np.arange(s.n_modes)  # phi_j(l - z) = (-1)^(j+1) phi_j(z)
            same_grid = a.t.size == b.t.size and float(np.max(np.abs(a.t - b.t))) == 0.0
            ctx.holds(f"{name}, {f}: the mirrored run has the same time grid", same_grid, "identical nodes",
                      f"{b.t.size} nodes")
            if not same_grid:
                continue
            e_mid = float(np.max(np.abs(a.u_mid - b.u_mid)) / np.max(np.abs(a.u_mid)))
            zq = np.array([0.2 * L, 0.35 * L])
            e_z = float(np.max(np.abs(a.deflection(zq) - b.deflection(L - zq))) / np.max(np.abs(a.u_mid)))
            e_q = float(np.max(np.abs(a.q_beam * sgn - b.q_beam)) / np.max(np.abs(a.q_beam)))
            e_f = float(np.max(np.abs(a.forces - b.forces)) / np.max(np.abs(a.forces)))
            ctx.at_most(f"{name}, {f}: u(l/2, t) identical", e_mid, tol, "u'(l/2) = u(l/2)")
            ctx.at_most(f"{name}, {f}: u'(z, t) = u(l_b − z, t) at z = 0.2, 0.35 l_b; q'_j = (−1)^(j+1) q_j",
                        max(e_z, e_q), tol, "mirror image")
            ctx.at_most(f"{name}, {f}: interaction forces identical", e_f, tol, "f'_i = f_i")
            if keep is None:
                keep = (a, b)
    if ctx.figures and keep:
        a, b = keep
        fig, ax = figure(1, 1, height=3.8)
        a0 = ax[0, 0]
        a0.plot(a.t, 1e3 * a.deflection(0.2 * L), "C0-", lw=1.2, label="u(0.2 l_b, t), original")
        a0.plot(b.t[::60], 1e3 * b.deflection(0.8 * L)[::60], "C0o", ms=3, mfc="none", label="u(0.8 l_b, t), mirrored")
        a0.plot(a.t, 1e3 * a.deflection(0.8 * L), "C1-", lw=1.2, label="u(0.8 l_b, t), original")
        a0.plot(b.t[::60], 1e3 * b.deflection(0.2 * L)[::60], "C1s", ms=3, mfc="none", label="u(0.2 l_b, t), mirrored")
        a0.invert_yaxis()
        a0.set_xlabel("t [s]")
        a0.set_ylabel("deflection [mm]")
        a0.set_title("paper example and its mirror image (oscillators entering at z = l_b with negative speed)")
        a0.legend(fontsize=8)
        fig.tight_layout()
        ctx.save(fig, "symmetry")
    ctx.note("""
**Statement checked.** The simply supported beam, its self-weight and its damping are symmetric about midspan,
and the mode shapes satisfy φ_j(l_b − z) = (−1)^(j+1) φ_j(z). If every oscillator follows the mirrored path
z'(t) = l_b − z(t) (entering at z = l_b at the same instant, with opposite speed and acceleration), the modal
equations of the mirrored scenario are those of the original with q_j → (−1)^(j+1) q_j, an orthogonal change of
sign, and the initial state (the symmetric self-weight deflection) is invariant. Hence the mirrored response is
u'(z, t) = u(l_b − z, t), the midspan deflection and every interaction force are identical, in both formulations,
including the jumps at the crossings (the one-sided limits of a negative speed).

**Tolerance.** The two runs are the same floating-point recurrence except that sin(jπ(l_b − z)/l_b) is rounded
differently from ±sin(jπz/l_b); the stable, non-dissipative scheme carries those O(ε) differences without
amplification, so at most one ulp per step accumulates: N ε relative, with N the number of steps.
""")
