"""Railway assessment throughput: `movosc rail` on a 20 m simply supported span (issue 16's target).

    python -m benchmarks.rail_bench [--per-train N] [--workers 2] [--out out/bench]

The full assessment is HSLM-A1 ... A10 as moving forces at 40-100 m/s every 0.25 m/s (241 speeds,
no refinement: 2,410 cases), the modes up to max(30 Hz, 1.5 f1, f3) (3 modes, f = 5, 20, 45 Hz),
20 steps per period of the highest, two workers. --per-train N runs every k-th speed so that N
speeds per train are run, and extrapolates the wall time to the full grid (labelled so).

Then one representative case (HSLM-A4 at 70 m/s) is taken apart, each part timed on its own
(median of 5): the engine alone (compiled.integrate on a prepared System and grid), the whole
simulate(), the whole case (scenario from its data, simulate, the figures at the deck points), and
a plain NumPy Newmark loop written here for the same modal equations with the axle forces
evaluated at every step (its deflection is compared with movosc's, to show it is the same system).
Finally the cost per case of the interaction train (examples/rail/interaction_train.toml, eight
rail cars, compiled engine) at one speed. The 1-minute load average is printed with each figure:
the machine is shared.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _median(f, repeat: int = 5) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def full(per_train: int | None, workers: int) -> dict:
    from movosc.runtime.studies.rail import plan as P
    from movosc.runtime.studies.rail.run import assess

    opts = P.Options(line_speed=300, track="ballasted", step=0.25, refine=0.0)
    full_speeds = 241
    if per_train is not None and per_train < full_speeds:
        step = 0.25 * math.ceil(full_speeds / per_train)
        opts = P.Options(line_speed=300, track="ballasted", step=step, refine=0.0)
    load0 = os.getloadavg()[0]
    cpu = []
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = assess(None, opts, out=tmp, workers=workers, progress=False, figures=False,
                     on_case=lambda o: cpu.append(o["cpu_s"]))
        wall = time.perf_counter() - t0
    n = len(res.rows)
    return {"cases": n, "speeds_per_train": n // 10, "wall_s": wall, "wall_per_case_ms": 1e3 * wall / n,
            "cpu_per_case_ms": 1e3 * sum(cpu) / n, "workers": workers, "failed": len(res.failed),
            "extrapolated_2410_cases_s": wall / n * 2410, "loadavg_1min_before": load0,
            "loadavg_1min_after": os.getloadavg()[0], "passed": res.passed}


def _numpy_newmark(scenario, t: np.ndarray) -> np.ndarray:
    """Plain Newmark (average acceleration) of the modal equations q'' + 2 zeta w q' + w^2 q = sum_k P_k phi(z_k)
    on the given nodes; returns q (N, n)."""
    b, n = scenario.bridge, scenario.n_modes
    w = scenario.frequencies
    c = 2 * b.damping_ratios(n) * w
    k = w * w
    L = b.length
    laws = [ref.law for ref in scenario.contacts]
    loads = np.array([veh.loads for veh in scenario.vehicles][0], dtype=float)
    order = np.argsort([-x for x in scenario.vehicles[0].positions])
    loads = loads[order]
    j = np.arange(1, n + 1)
    amp = math.sqrt(2.0 / (b.mass_per_length * L))

    def force(tn):
        z = np.array([law.z(tn, L) for law in laws])
        on = (z >= 0) & (z <= L)
        return amp * np.sin(np.outer(j, z[on]) * math.pi / L) @ loads[on]

    q = np.zeros((t.size, n))
    v = np.zeros(n)
    a = force(t[0]) - c * v - k * q[0]
    for i in range(1, t.size):
        h = t[i] - t[i - 1]
        qp = q[i - 1] + h * v + h * h * 0.25 * a
        vp = v + h * 0.5 * a
        a = (force(t[i]) - c * vp - k * qp) / (1 + 0.5 * h * c + 0.25 * h * h * k)
        q[i] = qp + 0.25 * h * h * a
        v = vp + 0.5 * h * a
    return q


def _where_the_engine_time_goes(sc, g, lib) -> dict:
    """cProfile of one compiled.integrate: cumulative ms of its parts (profiling adds its own overhead)."""
    import cProfile
    import pstats

    from movosc.runtime.engines import compiled
    from movosc.runtime.engines.assembly import System

    prof = cProfile.Profile()
    prof.enable()
    compiled.integrate(System(sc, "absolute"), g, lib=lib)
    prof.disable()
    st = pstats.Stats(prof)
    names = {"matrices": "dense System.matrices (static start, rest accelerations)",
             "outputs": "dense System.outputs (rest forces)", "inputs": "Run.inputs (per-node input matrix)",
             "plan": "slot plan", "coupled_nodes": "coupled nodes", "_roll": "compiled rolls (the steps)",
             "integrate": "compiled.integrate in all"}
    out = {}
    for (path, _, func), (_, _, _, ct, _) in st.stats.items():
        if func in names and ("engines" in path):
            out[names[func]] = round(1e3 * ct, 2)
    return out


def one_case() -> dict:
    from movosc.runtime.engines import compiled
    from movosc.runtime.engines import grid as grid_mod
    from movosc.runtime.engines.assembly import System
    from movosc.runtime.model import Scenario
    from movosc.runtime.simulate import simulate
    from movosc.runtime.studies.rail import cases
    from movosc.runtime.studies.rail import plan as P

    _, d, spec = _case_at_70(P.Options(line_speed=300, trains=("HSLM-A4",), step=30.0, refine=0.0))
    sc = Scenario.from_dict(d)
    res = simulate(sc)                       # builds (or loads) the compiled library
    g = grid_mod.for_scenario(sc)
    system = System(sc, "absolute")
    lib = compiled.library(compiled.Run(system, g, "exact", None, 0.25, 0.5).structure, system.modes.function)
    nodes = int(g.t.size)
    load0 = os.getloadavg()[0]
    t_engine = _median(lambda: compiled.integrate(System(sc, "absolute"), g, lib=lib))
    t_sim = _median(lambda: simulate(sc))
    t_case = _median(lambda: cases.run_case(0, d, spec))
    t0 = time.perf_counter()
    q = _numpy_newmark(sc, res.t)
    t_numpy = time.perf_counter() - t0
    phi = sc.bridge.mode_values(np.array([10.0]), sc.n_modes)[0]
    diff = float(np.max(np.abs(q @ phi - res.u_mid)) / np.max(np.abs(res.u_mid)))
    parts = _where_the_engine_time_goes(sc, g, lib)
    return {"case": "HSLM-A4 at 70 m/s, 3 modes", "nodes": nodes, "contacts": len(sc.contacts), "engine_parts_ms": parts,
            "engine_ms": 1e3 * t_engine, "simulate_ms": 1e3 * t_sim, "case_ms": 1e3 * t_case,
            "engine_us_per_node": 1e6 * t_engine / nodes, "numpy_loop_ms": 1e3 * t_numpy,
            "numpy_us_per_step": 1e6 * t_numpy / (nodes - 1), "numpy_vs_movosc_u_mid_rel": diff,
            "simulate_over_engine": t_sim / t_engine, "numpy_over_simulate": t_numpy / t_sim,
            "loadavg_1min": load0}


def _case_at_70(opts):
    """(mass case, case data, CaseSpec) of the first train of the first mass case of the default
    deck at 70 m/s."""
    import warnings

    from movosc.runtime.studies.rail import cases
    from movosc.runtime.studies.rail import plan as P
    from movosc.runtime.studies.rail.run import DEFAULT

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mc = P.mass_cases(dict(DEFAULT), opts)[0]
        tp = mc.trains[0]
        d = P.case_data(mc, tp, 70.0)
    return mc, d, cases.CaseSpec(mc.label, tp.label, 70.0, tuple(mc.probes), mc.deflection_probe, 1.0)


def interaction_case() -> dict:
    import warnings

    from movosc.runtime.studies.rail import cases
    from movosc.runtime.studies.rail import plan as P

    mc, d, spec = _case_at_70(P.Options(line_speed=300, step=30.0, refine=0.0,
                                        interaction=str(ROOT / "examples" / "rail" / "interaction_train.toml")))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        first = cases.run_case(0, d, spec)
        t_first = time.perf_counter() - t0
        t_case = _median(lambda: cases.run_case(0, d, spec), 3)
    return {"case": "8 rail cars (32 contacts, 80 DOFs) at 70 m/s, 3 modes", "nodes": first["row"]["n_nodes"],
            "dt_s": mc.dt, "first_case_s (incl. compile of the structure if not cached)": t_first,
            "case_ms": 1e3 * t_case, "status": first["status"], "loadavg_1min": os.getloadavg()[0]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--per-train", type=int, help="speeds run per train (default: all 241)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default="out/bench")
    args = p.parse_args(argv)
    out = {"one_case": one_case(), "interaction": interaction_case(), "full": full(args.per_train, args.workers)}
    f = out["full"]
    print(f"rail assessment, 20 m span, 10 HSLM-A trains x {f['speeds_per_train']} speeds = {f['cases']} cases, "
          f"{f['workers']} workers: {f['wall_s']:.1f} s wall ({f['wall_per_case_ms']:.1f} ms/case wall, "
          f"{f['cpu_per_case_ms']:.1f} ms CPU/case); 2,410 cases: {f['extrapolated_2410_cases_s']:.0f} s"
          f"{'' if f['cases'] >= 2410 else ' (extrapolated)'}; target 20 s; load {f['loadavg_1min_before']:.2f}")
    o = out["one_case"]
    print(f"one case ({o['case']}, {o['nodes']} nodes, {o['contacts']} axles): engine {o['engine_ms']:.1f} ms "
          f"({o['engine_us_per_node']:.2f} us/node), simulate {o['simulate_ms']:.1f} ms "
          f"({o['simulate_over_engine']:.1f} x engine), whole case {o['case_ms']:.1f} ms; plain NumPy Newmark "
          f"{o['numpy_loop_ms']:.0f} ms ({o['numpy_us_per_step']:.1f} us/step, {o['numpy_over_simulate']:.1f} x "
          f"simulate; same u_mid to {o['numpy_vs_movosc_u_mid_rel']:.1e})")
    print("  engine parts (cProfile, ms): " + "; ".join(f"{k} {v:g}" for k, v in o["engine_parts_ms"].items()))
    i = out["interaction"]
    print(f"interaction ({i['case']}, {i['nodes']} nodes): {i['case_ms']:.0f} ms per case "
          f"(first {i['first_case_s (incl. compile of the structure if not cached)']:.1f} s)")
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "rail_bench.json").write_text(json.dumps(out, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
