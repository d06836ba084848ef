"""Verification families of the oscillator itself: its two limits (k -> 0, a moving force; k -> infinity,
a moving mass) and streams of equal oscillators (resonance, build-up, interaction, cancellation).

Every truth comes from truth.py, never from the simulation; the beam and the helpers are cases.py's.
"""

from __future__ import annotations

import math

import numpy as np

from ...model import Oscillator, Scenario, TimeLaw
from . import truth as vt
from .cases import SOFT, G, newmark_history_error, paper_beam, scenario, truth_beam
from .harness import Context, family, figure, observed_order


@family("limits", "Limits of the oscillator: k → 0 (moving force) and k → ∞ (moving mass)")
def limits(ctx: Context) -> None:
    beam = paper_beam()
    tb = truth_beam(beam)
    T1 = 1 / tb.f1
    w1 = 2 * math.pi * tb.f1
    modes = 3
    per_period = 1000 if not ctx.fast else 600
    h = T1 / per_period
    alpha = 0.25  # not 0.2: 1/alpha odd cancels the free vibration after exit (stream section)
    v = tb.speed_for(alpha)
    T = beam.length / v
    m = 0.15 * beam.mass
    P = m * G
    t_end = T + T1
    x = beam.length / 2

    def run(ratio: float):
        osc = Oscillator(m, m * (ratio * w1) ** 2, 0.0, TimeLaw(0.0, v))
        return ctx.simulate(scenario(beam, [osc], modes, t_end, h))

    soft = run(SOFT)
    t = soft.t
    u_force = vt.moving_force(tb, P, v, x, t, modes=modes)
    scale = float(np.max(np.abs(u_force)))
    err_soft = float(np.max(np.abs(soft.u_mid - u_force))) / scale
    est = newmark_history_error(tb, alpha, modes, h, t_end)
    ctx.at_most(f"k → 0 limit: soft oscillator (ω_v = {SOFT:g} ω₁) vs Frýba ({modes} modes), max |Δu(l/2)| / max u",
                err_soft, est + 4 * SOFT ** 2 * w1 ** 2 * tb.static_midspan(P) / G, "Frýba series")
    # --- k -> 0
    low = [0.3, 0.1, 0.03, 0.01, 0.003] if not ctx.fast else [0.1, 0.01]
    d_u, d_f = [], []
    for ratio in low:
        r = run(ratio)
        d_u.append(float(np.max(np.abs(r.u_mid - soft.u_mid))) / scale)
        d_f.append(float(np.max(np.abs(r.forces[:, 0] / P - 1))))
    k_low = np.array(low) ** 2
    ctx.holds("k → 0: distance of u(l/2) to the moving force decreases monotonically",
              all(np.diff(d_u) < 0), "monotone decrease", " > ".join(f"{e:.1e}" for e in d_u))
    ctx.holds("k → 0: max |f/(m g) − 1| decreases monotonically (force → weight)",
              all(np.diff(d_f) < 0), "monotone decrease", " > ".join(f"{e:.1e}" for e in d_f))
    p_u = observed_order(k_low[-3:], d_u[-3:]) if len(low) >= 3 else observed_order(k_low, d_u)
    p_f = observed_order(k_low[-3:], d_f[-3:]) if len(low) >= 3 else observed_order(k_low, d_f)
    ctx.within("k → 0: order of the force distance in k (f − m g = k (u_a − u_w), u_a → 0)", p_f, 0.9, 1.1, "1")
    ctx.within("k → 0: order of the deflection distance in k", p_u, 0.9, 1.1, "1")
    # --- k -> infinity
    q_mm, f_mm = vt.moving_mass(tb, m, G, v, modes, t, substeps=1)
    u_mm = q_mm @ tb.phi(np.arange(1, modes + 1), x)[0]
    scale_m = float(np.max(np.abs(u_mm)))
    high = [2, 4, 8, 16, 32, 64] if not ctx.fast else [4, 16]
    ondeck = (t > 0.02 * T) & (t < 0.98 * T)
    e_u, e_f, keep = [], [], {}
    for ratio in high:
        r = run(ratio)
        e_u.append(float(np.max(np.abs(r.u_mid - u_mm))) / scale_m)
        e_f.append(float(np.max(np.abs(r.forces[ondeck, 0] - f_mm[ondeck]))) / P)
        keep[ratio] = r
    w_top = float(tb.omega(modes)) / w1
    above = [i for i, rr in enumerate(high) if rr > w_top]
    ctx.holds("k → ∞: distance of u(l/2) to the moving mass decreases monotonically",
              all(np.diff(e_u) < 0), "monotone decrease", " > ".join(f"{e:.1e}" for e in e_u))
    ctx.holds(f"k → ∞: contact force distance (on the deck) decreases monotonically once ω_v > ω_{modes} = {w_top:g} ω₁",
              all(np.diff([e_f[i] for i in above]) < 0), "monotone decrease",
              " > ".join(f"{e_f[i]:.1e}" for i in above))
    rk_floor = err_soft  # the Newmark error of this grid, measured against Frýba in row 1
    ctx.holds("k → ∞: the last distance lies above the Newmark error of this grid (row 1), so the trend is "
              "physics, not noise", e_u[-1] > rk_floor, f"> {rk_floor:.1e}", f"{e_u[-1]:.1e}")
    if ctx.figures:
        import matplotlib.ticker

        fig, ax = figure(2, 2, width=11, height=3.6)
        a = ax[0, 0]
        a.loglog(low, d_u, "C0o-", label="max |u(k) − u(force)| / max u")
        a.loglog(low, d_f, "C3s-", label="max |f/(m g) − 1|")
        a.loglog(low, d_f[-1] * (np.array(low) / low[-1]) ** 2, "k:", lw=0.8, label="∝ k")
        a.set_xlabel("ω_v / ω₁  (k → 0)")
        a.set_title("towards the moving force (truth: Frýba)")
        a.legend(fontsize=8)
        a = ax[0, 1]
        a.loglog(high, e_u, "C0o-", label="max |u(k) − u(mass)| / max u")
        a.loglog(high, e_f, "C3s-", label="max |f(k) − f(mass)| / (m g), on the deck")
        a.loglog(high, e_u[0] * (np.array(high) / high[0]) ** -2.0, "k:", lw=0.8, label="∝ 1/k")
        a.axvline(w_top, color="0.6", lw=0.8)
        a.text(w_top * 1.05, 0.05, f"ω_{modes} (highest retained mode)", color="0.4", fontsize=8)
        a.axhline(rk_floor, color="0.6", ls="--", lw=0.8, label="Newmark error of the grid (k → 0 row)")
        a.set_xticks(high, [str(x) for x in high], minor=False)
        a.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        a.set_xlabel("ω_v / ω₁  (k → ∞)")
        a.set_title("towards the moving mass (truth: RK4 of the moving-mass equations)")
        a.legend(fontsize=8, loc="lower left")
        a = ax[1, 0]
        a.plot(t / T1, 1e3 * u_force, "k-", lw=1.2, label="moving force (Frýba)")
        a.plot(t / T1, 1e3 * u_mm, "C3-", lw=1.2, label="moving mass (RK4)")
        for ratio, st in ((high[0], "C0--"), (high[-1], "C2:")):
            a.plot(t / T1, 1e3 * keep[ratio].u_mid, st, lw=1, label=f"oscillator ω_v = {ratio} ω₁")
        a.set_xlabel("t / T₁")
        a.set_ylabel("u(l/2) [mm]")
        a.invert_yaxis()
        a.legend(fontsize=8)
        a = ax[1, 1]
        a.plot(t / T1, f_mm / P, "C3-", lw=1.2, label="moving mass m (g − ü_w)")
        for ratio, st in ((high[0], "C0--"), (high[-1], "C2:")):
            a.plot(t / T1, keep[ratio].forces[:, 0] / P, st, lw=1, label=f"oscillator ω_v = {ratio} ω₁")
        a.axhline(1, color="k", lw=0.8, label="moving force")
        a.set_xlabel("t / T₁")
        a.set_ylabel("f / (m g)")
        a.set_xlim(0, T / T1)
        a.set_ylim(0.8, 1.25)
        a.set_title("contact force while on the deck")
        a.legend(fontsize=8)
        fig.suptitle(f"m = 0.15 m_b, α = {alpha:g}, undamped beam, {modes} modes, Δt = T₁/{per_period}", fontsize=10)
        fig.tight_layout()
        ctx.save(fig, "limits")
    ctx.note(f"""
**Setup.** One undamped oscillator, m = 0.15 m_b (the paper's mass ratio), c_v = 0, at α = {alpha:g} on the
undamped beam (self-weight off), {modes} modes, Δt = T₁/{per_period}; k is varied through ω_v/ω₁.

**k → 0.** By Eq. (8), f − m g = k (u_a − u_w) with u_a → 0: the force tends to the weight linearly in k,
and so does the deflection. The distances are measured from the softest oscillator (ω_v = {SOFT:g} ω₁) on the
same grid, so that the Newmark error cancels and the trend is the physics; that limit itself is compared with
Frýba's series truncated to the same {modes} modes (row 1). Its tolerance is an a-priori Newmark bound plus the
soft-spring residual: average acceleration keeps amplitudes and lengthens periods by (ωΔt)²/12, so the free part
of mode j (amplitude A_j ≤ 3 c_j r_j/|1 − r_j²| from Frýba's series, c_j = 96/(π⁴j⁴), r_j = α/j) drifts by at most
A_j ω_j t (ω_j Δt)²/12, and never by more than 2 A_j.
Orders in k are fitted on the three smallest k and must be 1 ± 0.1.

**k → ∞.** The truth is an independent integration of the moving-mass equations (a mass rigidly riding the
deck, convective acceleration v² u'' and Coriolis term 2 v u̇' included): classical RK4 written in
truth.py, on the same nodes, split at entry and exit, {modes} modes. Its own error is ~1e-10.
The deflection approaches it monotonically; the contact force only once ω_v exceeds the highest retained
beam frequency ω_{modes} = {w_top:g} ω₁, because below that the spring resonates with a beam mode and the
force is dominated by that content. The force therefore converges more slowly than the deflection.
""")


# ================================================================================================
@family("stream", "Stream of equal oscillators: resonance, build-up, interaction, cancellation")
def stream(ctx: Context) -> None:
    beam = paper_beam()
    tb = truth_beam(beam)
    T1 = 1 / tb.f1
    modes, per_period = 5, 400
    h = T1 / per_period
    m = 1000.0
    P = m * G
    u_st = tb.static_midspan(P)
    counts = [1, 2, 4, 8] if not ctx.fast else [1, 4, 8]
    spacings = {"1": 1.0, "1.5": 1.5, "2.5": 2.5}  # l_b / d
    tol = 2e-3
    results = {}

    def stream_scenario(ratio: float, count: int, osc_data: dict | None = None, h: float = h) -> Scenario:
        d = beam.length / ratio
        v = tb.f1 * d  # resonance: the spacing is crossed in one bridge period
        T = beam.length / v
        t_end = (count - 1) * d / v + T + T1
        o = dict(mass=m, stiffness=m * (SOFT * 2 * math.pi * tb.f1) ** 2, damping=0.0) if osc_data is None else osc_data
        data = {"beam": dict(length=beam.length, density=beam.density, youngs_modulus=beam.youngs_modulus,
                             area=beam.area, inertia=beam.inertia, damping_ratio=0.0, self_weight=False),
                "analysis": dict(modes=modes, t_start=-0.5 * h, t_end=t_end, dt=h, gravity=G),
                "stream": [dict(count=count, spacing=d, entry_time=0.0, speed=v, **o)]}
        return Scenario.from_dict(data)

    errs = []
    for key, ratio in spacings.items():
        d = beam.length / ratio
        v = tb.f1 * d
        for n in counts:
            res = ctx.simulate(stream_scenario(ratio, n))
            entries = [i * d / v for i in range(n)]
            t_end = res.t[-1]
            tp, _ = vt.moving_force_peak(tb, P, v, t_end, entries=entries)
            cp = float(res.u_mid.max())
            results[(key, n)] = (cp / u_st, tp / u_st, res)
            errs.append(abs(cp / tp - 1))
    ctx.at_most(f"peak u(l/2) of N ∈ {counts} moving forces at v = f₁ d, l_b/d ∈ {{1, 1.5, 2.5}}: max relative "
                "error", max(errs), tol, "superposed Frýba series")
    c1 = [results[("1", n)][0] for n in counts]
    t1 = [results[("1", n)][1] for n in counts]
    if not ctx.fast:
        # Richardson estimate of the integration error of the largest (most build-up) peak
        fine = ctx.simulate(stream_scenario(1.0, counts[-1], h=h / 2))
        cp = results[("1", counts[-1])][0]
        est = abs(cp - fine.u_mid.max() / u_st) * 4 / 3 / results[("1", counts[-1])][1]
        ctx.at_most(f"the step is fine enough: Richardson error estimate of the N = {counts[-1]} resonant peak "
                    f"(Δt = T₁/{per_period}, T₁/{2 * per_period})", est, tol, "< 0.2 %")
    ctx.holds("l_b/d = 1 (resonance, no cancellation): the peak grows with every added force",
              all(np.diff(c1) > 0), "strictly increasing (Frýba: " + " < ".join(f"{x:.3f}" for x in t1) + ")",
              " < ".join(f"{x:.3f}" for x in c1))
    n_hi, n_lo = counts[-1], counts[-2]
    growth_res = results[("1", n_hi)][0] / results[("1", n_lo)][0]
    for key in ("1.5", "2.5"):
        c, tr = results[(key, n_hi)], results[(key, n_lo)]
        ratio_c, ratio_t = c[0] / tr[0], c[1] / tr[1]
        ctx.close(f"l_b/d = {key} (cancellation): peak(N={n_hi}) / peak(N={n_lo})", ratio_t, ratio_c, 2 * tol)
        ctx.holds(f"l_b/d = {key}: no build-up, i.e. the growth from N={n_lo} to N={n_hi} is below a tenth of "
                  "the resonant one", (ratio_c - 1) < 0.1 * (growth_res - 1),
                  f"resonant growth {growth_res:.3f}", f"{ratio_c:.4f}")
    # interaction: real oscillators of the same weight at the resonant spacing
    osc_data = dict(mass=3280.0, stiffness=6.54e6, damping=1.46e4)  # the paper's oscillator 2
    P2 = osc_data["mass"] * G
    forces = ctx.simulate(stream_scenario(1.0, n_hi, dict(osc_data, stiffness=osc_data["mass"] * (SOFT * 2 * math.pi * tb.f1) ** 2, damping=0.0)))
    inter = ctx.simulate(stream_scenario(1.0, n_hi, osc_data))
    pf, pi_ = float(forces.u_mid.max()), float(inter.u_mid.max())
    d = beam.length
    tpk, _ = vt.moving_force_peak(tb, P2, tb.f1 * d, forces.t[-1], entries=[i * d / (tb.f1 * d) for i in range(n_hi)])
    ctx.close(f"N = {n_hi} moving forces of the weight of the paper's oscillator 2, l_b/d = 1: peak u(l/2)",
              tpk, pf, tol, unit="m", spec=".5e")
    ctx.holds("interaction (paper's oscillator 2: m = 3280 kg, ω_v = 1.50 ω₁, ζ_v = 0.05) reduces the resonant peak",
              pi_ < pf, f"< {pf * 1e3:.3f} mm (forces)", f"{pi_ * 1e3:.3f} mm ({pi_ / pf:.3f} × forces)")
    if ctx.figures:
        fig, ax = figure(2, 2, width=11, height=3.6)
        for a, key in zip((ax[0, 0], ax[0, 1], ax[1, 0]), spacings):
            res = results[(key, n_hi)][2]
            ratio = spacings[key]
            d = beam.length / ratio
            v = tb.f1 * d
            tr = vt.moving_force(tb, P, v, beam.length / 2, res.t, entries=[i * d / v for i in range(n_hi)])
            a.plot(res.t / T1, tr / u_st, "k-", lw=1.0, label="superposed Frýba series")
            a.plot(res.t[::4] / T1, res.u_mid[::4] / u_st, "C0.", ms=2, label="movosc")
            a.set_title(f"{n_hi} forces, l_b/d = {key}, v = f₁ d (α = {d / (2 * beam.length):.3f})")
            a.set_xlabel("t / T₁")
            a.set_ylabel("u(l/2) / u_st(P)")
            a.legend(fontsize=8, loc="upper left" if key == "1" else "lower center")
        a = ax[1, 1]
        for key, st in zip(spacings, ("C0o-", "C1s-", "C2^-")):
            a.plot(counts, [results[(key, n)][0] for n in counts], st, label=f"movosc, l_b/d = {key}")
            a.plot(counts, [results[(key, n)][1] for n in counts], "k+", ms=8)
        a.plot([], [], "k+", label="Frýba superposition")
        a.plot([n_hi], [pi_ / tb.static_midspan(P2)],
               "r*", ms=10, label="interacting oscillators (paper's osc. 2), l_b/d = 1")
        a.set_xlabel("number of moving loads N")
        a.set_ylabel("peak u(l/2) / u_st of one load")
        a.legend(fontsize=8)
        fig.tight_layout()
        ctx.save(fig, "stream")
    ctx.note(f"""
**Setup.** Undamped beam (self-weight off), {modes} modes, Δt = T₁/{per_period}; a [[stream]] of N equal loads at
spacing d travelling at v = f₁ d, so that a load enters every bridge period (resonance). Moving forces are the
soft oscillators of the Frýba section.

**Truth.** Superposition of Frýba's series for each load, delayed by d/v. A single crossing at speed parameter α
leaves a fundamental free vibration proportional to |cos(π/(2α))|; at resonance α = d/(2 l_b), so it vanishes for
l_b/d = 1.5 and 2.5 (α = 1/3, 1/5) — the cancellation spacings — and is largest for l_b/d = 1 (α = 1/2), where the
loads pump the first mode in phase and the peak grows with N.

**Tolerances.** Peaks: 0.2 %, as for one force; the build-up accumulates the phase drift of Newmark over N periods,
so the Richardson estimate of the error of the largest resonant peak is checked against the same 0.2 % (a row).
Ratios of two peaks: twice that.
"No build-up" is stated relative to the resonant case: the growth from N = {n_lo} to {n_hi} must be below a tenth of
the resonant growth ({growth_res:.3f}). Interaction: replacing the forces by the paper's oscillator 2 (same weight)
lowers the resonant peak — the oscillators detune the bridge (added mass) and dissipate energy through their
dashpots; the statement checked is the inequality, with the two values shown. At this resonant speed
(v = f₁ l_b = {tb.f1 * beam.length:.0f} m/s) the oscillators leave the deck with a large vertical velocity (the wheel
velocity jumps by v ∂u/∂z at the support), and movosc warns that some of them would lift off *on the rigid
approach after exit*; that does not affect the beam.
""")
