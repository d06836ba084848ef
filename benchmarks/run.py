"""`make bench`: what a user feels, the whole simulate(), next to the engine and plain peers, one run.

    python -m benchmarks.run --out out/bench [--runs 5] [--quick]

For every case (benchmarks/cases.py), in one process and on one thread (benchmarks/__init__.py):

* compiled engine alone: compiled.integrate on a built library (both formulations), and within
  it the compiled calls alone (`rolls`: the rolled steps and the left limits at the events);
* whole run: simulate(scenario) as a user calls it (checks, grid, System, engine, Result);
* peers written plainly (benchmarks/peers.py), started from the engine's initial state: a dense
  NumPy Newmark loop and SciPy solve_ivp (DOP853), and movosc's own reference engine; slow ones run
  the first steps of a case only (us/step stays comparable; differences are taken on those steps).

Each time is the median of --runs timed calls after an untimed warm-up (which also gives the
peak memory of Python/NumPy allocations under tracemalloc); differences are against the reference
engine (midspan deflection, m, and the whole state in the peers' coordinates). Also: `make
generate`, the one-off compile time of each build (into a fresh cache, never inside a timing),
the cold start of `movosc run` with and without figures, and how the compiled step scales with
modes and contacts on the deck (scaling.png). Writes out/bench/results.json, extra.json and
scaling.png; timings are figures, not assertions.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
from movosc.runtime import simulate
from movosc.runtime.engines import compiled, rolling
from movosc.runtime.engines import grid as grid_mod
from movosc.runtime.engines import reference as newmark
from movosc.runtime.engines.assembly import System
from movosc.runtime.engines.grid import TimeGrid
from movosc.runtime.model.validation import ScenarioWarning

from . import cases as case_mod
from . import peers
from .scaling import scaling_figure, scaling_point


def _prefix(g: TimeGrid, n: int | None) -> TimeGrid:
    if n is None or n >= g.t.size:
        return g
    return TimeGrid(g.t[:n], {k: v for k, v in g.events.items() if k < n})


def measure(fn, runs: int) -> tuple[float, float, float, object]:
    """(median wall s, median CPU s over `runs` timed calls, peak MB of the untimed warm-up, its result)."""
    tracemalloc.start()
    out = fn()
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    wall, cpu = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), peak, out


class RollTimer:
    """Time spent in the compiled calls (rolling.roll, rolling.evaluate) while installed."""

    def __init__(self):
        self.seconds = 0.0
        self._orig = (rolling.roll, rolling.evaluate)

    def _wrap(self, f):
        def timed(*a, **k):
            t0 = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                self.seconds += time.perf_counter() - t0
        return timed

    def __enter__(self):
        rolling.roll, rolling.evaluate = (self._wrap(f) for f in self._orig)
        return self

    def __exit__(self, *exc):
        rolling.roll, rolling.evaluate = self._orig


def _u_mid(system: System, x: np.ndarray) -> np.ndarray:
    phi = system.mode_values(system.scenario.bridge.length / 2)[0]
    return x[:, system.n_y:] @ phi


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _load() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def bench_case(case, runs: int, cache: str, log) -> tuple[list[dict], dict]:
    s = case.scenario
    g = grid_mod.for_scenario(s)
    N = g.t.size
    a = s.analysis
    beta, gamma = a.newmark_beta, a.newmark_gamma
    systems = {f: System(s, f) for f in ("absolute", "relative")}
    libs, compile_s = {}, {}
    for f in ("absolute", "relative"):
        libs[f] = compiled.prepare(s, f, cache_dir=cache)
        compile_s[f] = round(libs[f].build_seconds, 2) if libs[f].built else None
        log(f"  {case.name}: compiled {f} engine built in {libs[f].build_seconds:.1f} s "
            f"({'C' if libs[f].native else 'VM'})")
    n_ref = min(case.ref_steps or N, N)
    n_truth = min(case.truth_steps or n_ref, N)
    truth = {}
    for f in ("absolute", "relative"):          # the reference engine once, untimed: the differences' truth
        tr = newmark.integrate(systems[f], _prefix(g, n_truth), "exact", None, beta, gamma)
        truth[f] = (_u_mid(systems[f], tr.x), peers.normalised(s, tr.x))
    x0 = peers.normalised(s, newmark.integrate(systems["absolute"], _prefix(g, 1), "exact", None, beta, gamma).x[0])
    rows = []
    wall, cpu, peak, tr = measure(lambda: newmark.integrate(systems["absolute"], _prefix(g, n_ref), "exact", None,
                                                            beta, gamma), runs)
    rows.append(dict(engine="reference", formulation="absolute", steps=n_ref, wall=wall, cpu=cpu, peak_mb=peak,
                     x=peers.normalised(s, tr.x)))
    n_np = min(case.numpy_steps or N, N)
    ev_np = {k for k in g.events if k < n_np}
    wall, cpu, peak, (X, _, _) = measure(lambda: peers.numpy_newmark(s, g.t[:n_np], ev_np, beta, gamma, x0), runs)
    rows.append(dict(engine="numpy", formulation="absolute", steps=n_np, wall=wall, cpu=cpu, peak_mb=peak, x=X))
    n_ivp = min(case.ivp_steps or N, N)
    ev_ivp = {k for k in g.events if k < n_ivp}
    wall, cpu, peak, (X, _) = measure(lambda: peers.scipy_dop853(s, g.t[:n_ivp], ev_ivp, x0=x0), runs)
    rows.append(dict(engine="scipy-dop853", formulation="absolute", steps=n_ivp, wall=wall, cpu=cpu, peak_mb=peak, x=X))
    for f in ("absolute", "relative"):
        run = lambda f=f: compiled.integrate(systems[f], g, "exact", None, beta, gamma, lib=libs[f])  # noqa: E731
        wall, cpu, peak, tr = measure(run, runs)
        with RollTimer() as rt:
            for _ in range(runs):
                run()
        whole, whole_cpu, _, _ = measure(lambda f=f: simulate(s, f, cache_dir=cache), runs)
        rows.append(dict(engine="compiled", formulation=f, steps=N, wall=wall, cpu=cpu, peak_mb=peak,
                         x=peers.normalised(s, tr.x), compile_s=compile_s[f], rolls=rt.seconds / runs, whole=whole,
                         whole_cpu=whole_cpu))
    numpy_us = next(r["wall"] / (r["steps"] - 1) for r in rows if r["engine"] == "numpy") * 1e6
    out = []
    for r in rows:
        f = r["formulation"]
        n = min(r["steps"], n_truth)
        per = 1e6 / (r["steps"] - 1)
        diff = float(np.abs(_u_mid(systems[f], r["x"][:n]) - truth[f][0][:n]).max())
        row = dict(case=case.name, n_modes=s.n_modes, n_contacts=len(s.contacts), engine=r["engine"], formulation=f,
                   us_per_step=round(r["wall"] * per, 3), cpu_us_per_step=round(r["cpu"] * per, 3),
                   ratio_vs_numpy=round(numpy_us / (r["wall"] * per), 2), max_abs_diff=diff,
                   max_abs_diff_state=float(np.abs(r["x"][:n] - truth[f][1][:n]).max()), steps_timed=r["steps"] - 1,
                   diff_on_steps=n - 1, peak_mb=round(r["peak_mb"], 2))
        if r["engine"] == "compiled":
            row.update(compile_s=r["compile_s"], rolls_us_per_step=round(r["rolls"] * per, 3),
                       simulate_us_per_step=round(r["whole"] * per, 3), simulate_ms=round(1e3 * r["whole"], 2),
                       simulate_cpu_us_per_step=round(r["whole_cpu"] * per, 3),
                       simulate_over_engine=round(r["whole"] / r["wall"], 2),
                       simulate_ratio_vs_numpy=round(numpy_us / (r["whole"] * per), 1))
        out.append(row)
        extra = (f"  simulate() {row['simulate_us_per_step']:.2f} us/step (x{row['simulate_over_engine']} the engine, "
                 f"x{row['simulate_ratio_vs_numpy']} NumPy)" if r["engine"] == "compiled" else "")
        log(f"    {row['engine']:<13} {f:<9} {row['us_per_step']:12.2f} us/step  x{row['ratio_vs_numpy']:<8} "
            f"max|du_mid| = {diff:.2e} m{extra}")
    return out, {"case": case.name, "note": case.note, "nodes": N, "compile_s": compile_s}


def _cold_start(out: Path, runs: int, env: dict) -> dict:
    exe = Path(sys.executable).with_name("movosc")
    cmd0 = [str(exe)] if exe.exists() else [sys.executable, "-m", "movosc"]
    res = {}
    for label, extra in (("with_figures", []), ("no_figures", ["--no-figures"])):
        cmd = cmd0 + ["run", "--out", str(out / f"coldstart_{label}")] + extra
        subprocess.run(cmd, env=env, capture_output=True, check=True)       # warms the cache (and the OS)
        times = []
        for _ in range(runs):
            t0 = time.perf_counter()
            subprocess.run(cmd, env=env, capture_output=True, check=True)
            times.append(time.perf_counter() - t0)
        res[label] = round(statistics.median(times), 3)
    res["figures_add"] = round(res["with_figures"] - res["no_figures"], 3)
    res["figures_over_rest"] = round(res["figures_add"] / res["no_figures"], 2)
    return res


def _generate_time() -> float:
    with tempfile.TemporaryDirectory(prefix="movosc-bench-generate-") as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "movosc.symbolic.export", tmp], capture_output=True, check=True)
        return round(time.perf_counter() - t0, 2)


def table(rows: list[dict]) -> str:
    head = (f"{'case':<10} {'n_b':>4} {'n_c':>4} {'engine':<13} {'form.':<8} {'steps':>6} {'us/step':>10} "
            f"{'x NumPy':>8} {'simulate()':>11} {'/engine':>8} {'x NumPy':>8} {'max|du_mid| m':>14}")
    lines = [head, "-" * len(head)]
    for r in rows:
        whole = (f"{r['simulate_us_per_step']:>11.2f} {r['simulate_over_engine']:>8.2f} "
                 f"{r['simulate_ratio_vs_numpy']:>8.1f}") if "simulate_us_per_step" in r else " " * 29
        lines.append(f"{r['case']:<10} {r['n_modes']:>4} {r['n_contacts']:>4} {r['engine']:<13} "
                     f"{r['formulation'][:8]:<8} {r['steps_timed']:>6} {r['us_per_step']:>10.2f} "
                     f"{r['ratio_vs_numpy']:>8.1f} {whole} {r['max_abs_diff']:>14.2e}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out/bench")
    ap.add_argument("--runs", type=int, default=5, help="timed runs per measurement (median), after one warm-up")
    ap.add_argument("--quick", action="store_true", help="paper case only, 2 runs, no scaling (a smoke test)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = 2 if args.quick else max(1, args.runs)
    log = lambda msg: print(msg, flush=True)  # noqa: E731
    warnings.simplefilter("ignore", ScenarioWarning)
    t_all = time.perf_counter()
    cache = tempfile.mkdtemp(prefix="movosc-bench-cache-")   # fresh: every build below is timed once
    env = dict(os.environ, MOVOSC_CACHE_DIR=cache)
    machine = {"cores": os.cpu_count(), "cpu": _cpu_model(), "python": platform.python_version(),
               "platform": platform.platform(), "load_at_start": _load()}
    log(f"movosc bench: {machine['cores']} cores ({machine['cpu']}), load {machine['load_at_start']}")
    extra: dict = {"machine": machine, "runs": runs, "cache": cache}
    if not args.quick:
        extra["make_generate_s"] = _generate_time()
        log(f"  make generate (exporter into a temporary folder): {extra['make_generate_s']} s")
    chosen = case_mod.all_cases()[:1] if args.quick else case_mod.all_cases()
    rows, info = [], []
    for case in chosen:
        log(f"case {case.name}: {case.note}")
        r, i = bench_case(case, runs, cache, log)
        rows += r
        info.append(i)
    extra["cases"] = info
    if not args.quick:
        log("scaling of the compiled step (absolute; every oscillator on the deck, no crossings)")
        extra["scaling_modes"] = [scaling_point(m, 5, 5.0, cache, runs) for m in (5, 10, 20, 50, 100, 200)]
        extra["scaling_on_deck"] = [scaling_point(20, n, 1.5, cache, runs) for n in (1, 2, 4, 8, 16)]
        extra["scaling_figure"] = str(scaling_figure(extra["scaling_modes"], extra["scaling_on_deck"],
                                                     out / "scaling.png"))
    extra["cold_start_s"] = _cold_start(out, runs, env)
    extra["load_at_end"] = _load()
    extra["total_s"] = round(time.perf_counter() - t_all, 1)
    (out / "results.json").write_text(json.dumps(rows, indent=1) + "\n")
    (out / "extra.json").write_text(json.dumps(extra, indent=1) + "\n")
    print()
    print(f"movosc benchmarks on {machine['cores']} cores ({machine['cpu']}); median of {runs} runs after a warm-up")
    print(table(rows))
    print()
    for i in info:
        print(f"{i['case']}: {i['nodes']} nodes; compile (s): {i['compile_s']}; {i['note']}")
    for key, title in (("scaling_modes", "modes (5 oscillators on the deck)"),
                       ("scaling_on_deck", "oscillators on the deck (20 modes)")):
        if key in extra:
            print(f"\nscaling with {title}:")
            print(f"  {'n_b':>4} {'n_on':>5} {'step us':>9} {'integrate us':>13} {'ns/(n_b n_on)':>14} {'compile s':>10}")
            for p in extra[key]:
                print(f"  {p['n_modes']:>4} {p['n_on_deck']:>5} {p['roll_us_per_step']:>9.2f} {p['us_per_step']:>13.2f} "
                      f"{p['ns_per_mode_and_oscillator']:>14.1f} {str(p['compile_s']):>10}")
    if "make_generate_s" in extra:
        print(f"\nmake generate: {extra['make_generate_s']} s")
    cs = extra["cold_start_s"]
    print(f"cold start of `movosc run` (paper example, warm cache): {cs['with_figures']} s with figures, "
          f"{cs['no_figures']} s with --no-figures (figures add {cs['figures_over_rest']} x the rest)")
    print(f"load average: start {machine['load_at_start']}, end {extra['load_at_end']}; total {extra['total_s']} s")
    print(f"wrote {out / 'results.json'}, {out / 'extra.json'}" + (f", {extra['scaling_figure']}"
                                                                     if "scaling_figure" in extra else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
