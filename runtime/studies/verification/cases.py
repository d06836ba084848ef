"""Verification families against closed-form physics: moving force (Fryba), static limit; and the helpers
every family shares (the paper's beam, a force-like oscillator, scenarios, Newmark's history error).
The oscillator's limits and streams are in limits_and_streams.py.

Every truth comes from truth.py, never from the simulation. The common bridge is the
paper's 27.5 m beam (f_1 = 4.74 Hz) with its self-weight off, so that only the moving load acts.
"""

from __future__ import annotations

import math

import numpy as np

from ...model import Analysis, Beam, Oscillator, Scenario, TimeLaw
from . import truth as vt
from .harness import Context, family, figure

G = 9.81
SOFT = 1e-3  # omega_v / omega_1 of the oscillator used as a moving constant force


def paper_beam(damping_ratio: float = 0.0, self_weight: bool = False) -> Beam:
    """The beam of the paper's Section 5 (27.5 m, rho A = 2385 kg/m, EJ = 1.2425e10 N m^2)."""
    return Beam(27.5, 2500.0, 3.5e10, 0.954, 0.355, damping_ratio, self_weight)


def truth_beam(beam: Beam) -> vt.BeamData:
    return vt.BeamData(beam.length, beam.bending_stiffness, beam.mass_per_length)


def force_oscillator(beam: Beam, mass: float, speed: float, entry: float = 0.0) -> Oscillator:
    """An oscillator that acts as the constant force m g: a spring so soft that the mass stays still.

    f = m g + k (u_a - u_w) (Eq. 8): with omega_v = SOFT omega_1 the dynamic part is
    |f/(m g) - 1| <= SOFT^2 omega_1^2 (|u_a| + |u_w|) / g ~ 1e-7, whatever the speed; a stiff light
    oscillator instead leaves the inertia m u_w'' and a stiff mode for the integrator.
    """
    w1 = float(beam.omega(1))
    return Oscillator(mass, mass * (SOFT * w1) ** 2, 0.0, TimeLaw(entry, speed))


def scenario(beam: Beam, oscillators, modes: int, t_end: float, dt: float, t_start: float | None = None,
             title: str = "") -> Scenario:
    """Start half a step before the first entry (the beam is at rest and unloaded until then)."""
    t0 = -0.5 * dt if t_start is None else t_start
    return Scenario(beam, tuple(oscillators), Analysis(modes=modes, t_start=t0, t_end=t_end, dt=dt, gravity=G),
                    title)


def newmark_history_error(tb: vt.BeamData, alpha: float, modes: int, h: float, t_end: float) -> float:
    """A-priori bound of the Newmark (average acceleration) error of a moving-force midspan history,
    relative to P l^3 / (48 EJ).

    The scheme keeps amplitudes exactly and lengthens periods by (omega h)^2 / 12, so a free
    oscillation of amplitude A_j drifts by A_j omega_j t (omega_j h)^2 / 12 after time t. From
    Fryba's series the oscillating part of mode j is at most 3 c_j r_j / |1 - r_j^2| (c_j = 96 /
    (pi^4 j^4) at midspan, r_j = alpha / j; the factor 3 covers the free vibration after exit). The
    forced part is smooth (frequency j pi v / l) and contributes at the same order times r_j^2.
    At resonance (r_j = 1) Duhamel's integral bounds the response by omega_j l / v instead, and no
    drift exceeds 2 A_j (this caps the poorly resolved high modes, whose amplitudes are tiny).
    """
    j = np.arange(1, modes + 1, dtype=float)
    w = tb.omega(j)
    r = alpha / j
    c = 96 / math.pi ** 4 / j ** 4 * np.abs(np.sin(j * math.pi / 2))
    # Duhamel: |eta_j| <= omega_j T (the load acts for T = l/v), which bounds the resonant case r_j = 1
    wT = w * tb.length / tb.speed_for(alpha)
    with np.errstate(divide="ignore"):
        amp = c * np.minimum(3 * r / np.abs(1 - r * r), wT) + c * r * r
    # a phase drift cannot displace a mode by more than twice its amplitude
    return float(np.sum(np.minimum(amp * w * t_end * (w * h) ** 2 / 12, 2 * amp)))


# ================================================================================================
@family("fryba", "Moving constant force: Frýba's closed form")
def fryba(ctx: Context) -> None:
    beam = paper_beam()
    tb = truth_beam(beam)
    T1 = 1 / tb.f1
    modes, per_period = 9, 400
    h = T1 / per_period
    m = 1000.0
    P = m * G
    u_st = tb.static_midspan(P)
    if ctx.fast:
        alphas, fine = [0.25, 0.62, 1.5], []
    else:
        alphas = [round(a, 3) for a in np.arange(0.05, 2.0001, 0.05)]
        fine = [round(a, 3) for a in np.arange(0.575, 0.6651, 0.015)]
    rows = []
    f_dev = 0.0
    for a in sorted(set(alphas) | set(fine)):
        v = tb.speed_for(a)
        T = beam.length / v
        res = ctx.simulate(scenario(beam, [force_oscillator(beam, m, v)], modes, T + T1, h))
        u = res.u_mid
        forced = res.t <= T + 1e-12
        c_all, c_forced, c_free = u.max() / u_st, u[forced].max() / u_st, u[~forced].max() / u_st
        t_all, t_forced, t_free = (vt.fryba_daf(tb, a, phase=p) for p in ("all", "forced", "free"))
        trunc = abs(vt.fryba_daf(tb, a, modes=modes) - t_all) / t_all
        integ = math.nan
        if a in alphas and not ctx.fast:
            # Richardson estimate of the integration error of the peak: |DAF_h - DAF_h/2| * 4/3
            half = ctx.simulate(scenario(beam, [force_oscillator(beam, m, v)], modes, T + T1, h / 2))
            integ = abs(c_all - half.u_mid.max() / u_st) * 4 / 3 / t_all
        rows.append(dict(alpha=a, c_all=c_all, c_forced=c_forced, c_free=c_free, t_all=t_all,
                         t_forced=t_forced, t_free=t_free, trunc=trunc, integ=integ, t=res.t, u=u / u_st,
                         grid=a in alphas))
        f_dev = max(f_dev, float(np.max(np.abs(res.forces[:, 0] / P - 1))))
    grid = [r for r in rows if r["grid"]]
    tol = 2e-3
    e_all = max(abs(r["c_all"] / r["t_all"] - 1) for r in grid)
    e_forced = max(abs(r["c_forced"] / r["t_forced"] - 1) for r in grid)
    e_free = max(abs(r["c_free"] - r["t_free"]) for r in grid)
    worst = max(grid, key=lambda r: abs(r["c_all"] / r["t_all"] - 1))
    span = f"{len(grid)} speeds α ∈ [{grid[0]['alpha']:g}, {grid[-1]['alpha']:g}]"
    ctx.at_most(f"peak midspan DAF, crossing + 1 T₁ free, {span}: max relative error", e_all, tol,
                f"Frýba series (61 modes); worst α = {worst['alpha']:g}: {worst['t_all']:.5f}")
    ctx.at_most(f"peak DAF of the forced phase (load on the deck), {span}: max relative error", e_forced, tol,
                "Frýba series, forced phase")
    ctx.at_most(f"peak DAF of the free vibration after exit, {span}: max error in DAF units", e_free, tol,
                "Frýba series, free phase")
    if not ctx.fast:
        budget = max(r["trunc"] + r["integ"] for r in grid)
        ctx.at_most("the discretisation is fine enough: max over α of truncation + Richardson error estimate",
                    budget, tol, "< 0.2 %")
    bound = 4 * SOFT ** 2 * float(beam.omega(1)) ** 2 * u_st / G
    ctx.at_most(f"the soft oscillator (ω_v = {SOFT:g} ω₁) acts as the constant force m g: max |f/(m g) − 1|",
                f_dev, bound, "0 (moving force)")
    if fine:
        fr = [r for r in rows if 0.57 <= r["alpha"] <= 0.67]
        fa = np.array([r["alpha"] for r in fr])
        c_peak, c_at = _parabolic_max(fa, np.array([r["c_all"] for r in fr]))
        ta = np.linspace(0.57, 0.67, 41)
        t_curve = np.array([vt.fryba_daf(tb, a) for a in ta])
        t_peak, t_at = _parabolic_max(ta, t_curve)
        ctx.close("maximum of the DAF curve (value)", t_peak, c_peak, tol)
        # a flat maximum: a DAF error e moves its abscissa by sqrt(2 e / |DAF''|)
        curv = abs(np.polyfit(ta, t_curve, 2)[0]) * 2
        d_alpha = math.sqrt(2 * tol * t_peak / curv)
        ctx.close("speed parameter α of the maximum", t_at, c_at, d_alpha, relative=False, spec=".4f")
    # ---- figure
    if ctx.figures:
        dense = np.linspace(0.03, 2.0, 100 if not ctx.fast else 30)
        curves = {p: np.array([vt.fryba_daf(tb, a, phase=p) for a in dense]) for p in ("forced", "free")}
        curves["all"] = np.maximum(curves["forced"], curves["free"])
        fig, ax = figure(3, 1, height=3.3)
        a0 = ax[0, 0]
        a0.plot(dense, curves["all"], "k-", lw=1.4, label="Frýba series: overall peak")
        a0.plot(dense, curves["forced"], "C0--", lw=1, label="Frýba: forced phase")
        a0.plot(dense, curves["free"], "C1:", lw=1.2, label="Frýba: free vibration after exit")
        ga = [r["alpha"] for r in rows]
        a0.plot(ga, [r["c_all"] for r in rows], "ko", ms=3.5, mfc="none", label="movosc overall")
        a0.plot(ga, [r["c_forced"] for r in rows], "C0x", ms=4, label="movosc forced")
        a0.plot(ga, [r["c_free"] for r in rows], "C1+", ms=5, label="movosc free")
        if fine:
            a0.axvline(t_at, color="k", lw=0.6, ls=":")
            a0.annotate(f"maximum: Frýba {t_peak:.4f} at α = {t_at:.3f}\n             movosc {c_peak:.4f} at α = {c_at:.3f}",
                        (c_at, c_peak), (1.05, 1.8), color="C3", fontsize=8.5,
                        arrowprops=dict(arrowstyle="->", color="C3"))
        a0.set_xlabel("speed parameter α = v / (2 f₁ l_b)")
        a0.set_ylabel("DAF = max u(l/2) / (P l³/48EJ)")
        a0.set_title(f"moving constant force on an undamped simply supported beam ({modes} modes, Δt = T₁/{per_period})")
        a0.legend(ncol=2, loc="lower center")
        a0.set_ylim(0, 2.05)
        a1 = ax[1, 0]
        a1.semilogy(ga, [abs(r["c_all"] / r["t_all"] - 1) for r in rows], "ko", ms=3.5, mfc="none",
                    label="|error| overall peak")
        a1.semilogy(ga, [r["trunc"] + 1e-12 for r in rows], "C2.", label=f"modal truncation ({modes} modes), from the series")
        a1.semilogy(ga, [r["integ"] for r in rows], "C4_", ms=8, label="Newmark error, Richardson estimate (Δt, Δt/2)")
        a1.axhline(tol, color="C3", ls="--", label="tolerance 0.2 %")
        a1.set_xlabel("α")
        a1.set_ylim(1e-7, 1e-1)
        a1.set_ylabel("relative error of the peak DAF")
        a1.legend(ncol=2, fontsize=8)
        a2 = ax[2, 0]
        for r in rows:
            if r["alpha"] in (0.25, 0.62, 1.5) or (not fine and r is rows[1]):
                tt = r["t"]
                v = tb.speed_for(r["alpha"])
                T = beam.length / v
                a2.plot(tt / T1, vt.moving_force(tb, 1.0, v, beam.length / 2, tt) / tb.static_midspan(1.0), "k-",
                        lw=0.8)
                a2.plot(tt[::6] / T1, r["u"][::6], ".", ms=2.5, label=f"movosc α = {r['alpha']:g} (exit at {T / T1:.2f} T₁)")
        a2.plot([], [], "k-", lw=0.8, label="Frýba series")
        a2.set_xlabel("t / T₁ (entry at 0)")
        a2.set_ylabel("u(l/2, t) / (P l³/48EJ)")
        a2.legend(fontsize=8)
        fig.tight_layout()
        ctx.save(fig, "fryba")
    table = ["| α | DAF Frýba | DAF movosc | rel. error | forced: Frýba / movosc | free: Frýba / movosc | truncation | Newmark (Richardson) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        table.append(f"| {r['alpha']:g} | {r['t_all']:.5f} | {r['c_all']:.5f} | {abs(r['c_all'] / r['t_all'] - 1):.1e} | "
                     f"{r['t_forced']:.5f} / {r['c_forced']:.5f} | {r['t_free']:.5f} / {r['c_free']:.5f} | "
                     f"{r['trunc']:.1e} | {'–' if math.isnan(r['integ']) else format(r['integ'], '.1e')} |")
    ctx.note(f"""
**Setup.** Undamped beam (ζ_b = 0, self-weight off), {modes} modes, Δt = T₁/{per_period}, absolute
formulation. The moving force is an oscillator with a spring so soft (ω_v = {SOFT:g} ω₁, c_v = 0) that
its mass stays still: by Eq. (8) the force on the deck is f = m g + k (u_a − u_w), and the dynamic
part k (u_a − u_w) ≤ (ω_v/ω₁)² ω₁² · 4 u_st / g ≈ 1e-7 of m g (|u_w| < 2 u_st since DAF < 2, and |u_a| ≤ |u_w|;
a row checks it on every run). A stiff,
light oscillator was rejected: it leaves the inertia m ü_w (which contains v² u'' and grows with α)
and a stiff mode for the integrator. The DAF is max u(l/2, t) / (P l³/48EJ), so P cancels.

**Truth.** Frýba's modal series for a constant force on an undamped simply supported beam, each mode
in closed form (forced response from rest, resonance r_j = α/j = 1 by its limit), then free vibration
from the exit state; 61 modes (tail < 1e-7). The peak is searched on 400 samples per T₁ and refined.
The window is the crossing plus one fundamental period after exit, for truth and movosc alike.

**Tolerance 0.2 %** (the issue's target). Budget per α (table and middle panel): the modal truncation
of {modes} modes, computed from the series itself (≤ 1e-4), and the integration error of the peak,
estimated by Richardson from a second run at Δt/2 (|DAF_Δt − DAF_Δt/2| · 4/3; it includes the sampling
of the peak on the nodes). Both stay an order of magnitude below 0.2 %, so Δt = T₁/{per_period} and
{modes} modes are "fine enough" by measurement, not by assumption. (Average acceleration keeps the
amplitude of an undamped vibration exactly and only lengthens its period by (ωΔt)²/12, which is why
the peaks are more accurate than the histories.)
The α of the maximum has tolerance sqrt(2 · 0.2 % · DAF_max / |DAF''|): a flat maximum moves that
much for a DAF error at the tolerance.

**Finding.** The full series has its maximum DAF ≈ 1.732 at α ≈ 0.62; the often quoted
1.743 is the one-mode approximation (0.9855 × max η₁), which this series reproduces when truncated
to one mode (1.7429 at α = 0.62).

movosc warns that Δt = T₁/{per_period} leaves about 5 steps per period of mode {modes} (10 at Δt/2). Intended:
mode {modes} carries 1/{modes ** 4} of the static deflection, and the Richardson rows show that the peaks do not
depend on how well it is resolved.
""")
    ctx.note("<details><summary>DAF at every speed</summary>\n\n" + "\n".join(table) + "\n\n</details>")


def _parabolic_max(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Vertex of the parabola through the best sample and its neighbours: (max value, abscissa)."""
    k = int(np.clip(np.argmax(y), 1, len(y) - 2))
    c = np.polyfit(x[k - 1:k + 2], y[k - 1:k + 2], 2)
    xm = -c[1] / (2 * c[0])
    return float(np.polyval(c, xm)), float(xm)


# ================================================================================================
@family("static", "Static limit: a very slow oscillator follows the influence line")
def static(ctx: Context) -> None:
    zeta = 0.02
    beam = paper_beam(damping_ratio=zeta)
    tb = truth_beam(beam)
    T1 = 1 / tb.f1
    w1 = 2 * math.pi * tb.f1
    modes = 5
    alpha = 1e-3
    v = tb.speed_for(alpha)
    T = beam.length / v
    osc = Oscillator(9840.0, 7.07e6, 5.28e4, TimeLaw(0.0, v))  # the paper's oscillator 1
    P = osc.mass * G
    h = T1 / 10
    x = beam.length / 2
    zr = np.linspace(0, beam.length, 401)
    u_st_max = vt.influence_exact(tb, P, x, np.array([x]))[0]
    # --- tolerances
    lmid = (0.1, 0.9)
    s_modal = np.max(np.abs(np.gradient(vt.influence_modal(tb, P, x, zr, modes), zr))) * beam.length / (math.pi * u_st_max)
    decay = math.exp(-zeta * w1 * lmid[0] * T)
    tol_qs = 2 * (2 * zeta * alpha * s_modal + alpha ** 2) + alpha * decay
    trunc = vt.truncation_bound(tb, P, modes, x) / u_st_max
    H = sum(1 / j for j in range(1, modes + 1))
    tol_f = (96 / math.pi ** 4) * alpha * H * w1 ** 2 * u_st_max / G + (math.pi * v / beam.length) ** 2 * u_st_max / G
    for formulation in ("absolute", "relative"):
        res = ctx.simulate(scenario(beam, [osc], modes, T, h), formulation)
        z = np.clip(osc.law.z(res.t, beam.length), 0, beam.length)
        mid = (z > lmid[0] * beam.length) & (z < lmid[1] * beam.length)
        u_modal = vt.influence_modal(tb, P, x, z, modes)
        u_exact = vt.influence_exact(tb, P, x, z)
        dev_modal = np.abs(res.u_mid - u_modal) / u_st_max
        dev_exact = np.abs(res.u_mid - u_exact) / u_st_max
        f_dev = np.abs(res.forces[:, 0] / P - 1)
        tag = f"{formulation}: "
        ctx.at_most(tag + f"u(l/2) vs the {modes}-mode static influence line, load in [{lmid[0]:g}, {lmid[1]:g}] l_b "
                    "(max dev. / max static)", float(dev_modal[mid].max()), tol_qs, "modal influence line")
        ctx.at_most(tag + "u(l/2) vs the exact beam formula P a (3l² − 4a²)/48EJ, same range",
                    float(dev_exact[mid].max()), tol_qs + trunc, "exact beam formula")
        ctx.at_most(tag + "interaction force equals the weight over the whole crossing: max |f/(m g) − 1|",
                    float(f_dev.max()), tol_f, "m g")
        if formulation == "absolute":
            keep = (res, z, dev_modal, dev_exact, f_dev)
    # the truth itself: modal series against the exact formula, within the a-priori bound
    gap = float(np.max(np.abs(vt.influence_modal(tb, P, x, zr, modes) - vt.influence_exact(tb, P, x, zr)))) / u_st_max
    ctx.at_most(f"truth consistency: {modes}-mode influence line vs exact formula (max over z)", gap, trunc,
                "≤ Σ_{j>n} 2Pl³/(π⁴EJ j⁴)|sin(jπ/2)|")
    if ctx.figures:
        res, z, dev_modal, dev_exact, f_dev = keep
        fig, ax = figure(3, 1, height=2.9)
        k = slice(None, None, max(1, res.t.size // 3000))
        ax[0, 0].plot(zr / beam.length, 1e3 * vt.influence_exact(tb, P, x, zr), "k-", lw=1.2, label="exact beam formula")
        ax[0, 0].plot(zr / beam.length, 1e3 * vt.influence_modal(tb, P, x, zr, modes), "C1--", lw=1, label=f"{modes}-mode influence line")
        ax[0, 0].plot(z[k] / beam.length, 1e3 * res.u_mid[k], "C0.", ms=1.5, label=f"movosc, α = {alpha:g} (v = {v:.3f} m/s); the three coincide at this scale")
        ax[0, 0].set_ylabel("u(l/2) [mm]")
        ax[0, 0].invert_yaxis()
        ax[0, 0].legend()
        ax[0, 0].set_title(f"paper oscillator 1 crossing at α = {alpha:g} (ζ_b = {zeta:g}, {modes} modes, Δt = T₁/10)")
        ax[1, 0].semilogy(z[k] / beam.length, dev_modal[k] + 1e-12, "C0-", lw=0.8, label="|movosc − modal influence line| / max")
        ax[1, 0].semilogy(z[k] / beam.length, dev_exact[k] + 1e-12, "C2-", lw=0.8, label="|movosc − exact formula| / max")
        ax[1, 0].axhline(tol_qs, color="C0", ls="--", lw=0.8, label="tolerance (quasi-static)")
        ax[1, 0].axhline(tol_qs + trunc, color="C2", ls="--", lw=0.8, label="tolerance + truncation bound")
        ax[1, 0].axvspan(0, lmid[0], color="0.9", zorder=0, label="not compared (entry transient ~ α near the supports)")
        ax[1, 0].axvspan(lmid[1], 1, color="0.9", zorder=0)
        ax[1, 0].set_ylim(1e-8, 1e-2)
        ax[1, 0].legend(fontsize=7.5, ncol=2, loc="lower center")
        ax[1, 0].set_ylabel("deviation")
        ax[2, 0].semilogy(z[k] / beam.length, f_dev[k] + 1e-14, "C3-", lw=0.8, label="|f/(m g) − 1|")
        ax[2, 0].axhline(tol_f, color="C3", ls="--", lw=0.8, label="tolerance")
        ax[2, 0].set_ylim(1e-10, 1e-2)
        ax[2, 0].set_ylabel("force deviation")
        ax[2, 0].set_xlabel("load position z / l_b")
        ax[2, 0].legend(fontsize=8)
        fig.tight_layout()
        ctx.save(fig, "static")
    ctx.note(f"""
**Setup.** The paper's oscillator 1 (m = 9840 kg, ω_v = 26.8 rad/s, ζ_v = 0.10) crosses the paper's beam
with ζ_b = {zeta:g} (self-weight off) at α = {alpha:g} (v = {v:.4f} m/s, crossing {T:.1f} s = {T / T1:.0f} T₁),
{modes} modes, Δt = T₁/10, both formulations.

**Truth.** The static deflection at midspan under P = m g at z(t): the {modes}-mode modal series
Σ 2Pl³/(π⁴EJ j⁴) sin(jπ/2) sin(jπz/l) and the elementary formula P b x (l² − b² − x²)/(6EJ l).

**Tolerances.** A moving load deviates from its influence line by (i) a free vibration excited at entry
and exit, of relative amplitude ≤ α (Frýba's series: α/j per mode), and (ii) the quasi-static lag of the
damped beam, 2 ζ α times the slope factor s = {s_modal:.3f} of the influence line, plus α² from
inertia. The comparison uses load positions in [{lmid[0]:g}, {lmid[1]:g}] l_b: there the entry vibration has
decayed by exp(−ζ ω₁ t) = {decay:.1e} and the exit one has not started. Tolerance = 2 × (2ζαs + α²) + α e^(−ζω₁t)
= {tol_qs:.2e} (factor 2 for the terms beyond leading order). Against the exact formula add the
a-priori truncation bound Σ_(j>{modes}) 2Pl³/(π⁴EJ j⁴)|sin(jπ/2)| / max = {trunc:.2e}, which is attained at
midspan, so that row is sharp. Force: f − m g = −m ü_a, and the mass follows the wheel, whose
acceleration is at most ω_j² times the free-vibration amplitude α/j of each mode, summed:
(96/π⁴) α H_n ω₁² u_st/g + (πv/l)² u_st/g = {tol_f:.1e} (a loose bound; it holds from entry to exit).

movosc warns that Δt = T₁/10 leaves 0.4 steps per period of mode 5. That is intended here: at α = 1e-3 every
mode responds quasi-statically, and average acceleration is unconditionally stable and reproduces a static
response exactly; the rows above measure the result.
""")
