"""Cost of a road profile: the paper example on an ISO 8608 class C road against the smooth run.

    python -m benchmarks.profiles_bench --out out/bench [--runs 7]

Whole simulate() calls (compiled engine, absolute formulation), median of --runs after a warm-up
(the one-off C builds are excluded), one BLAS thread (benchmarks/__init__.py):

* same grid: the paper's example (t_start = -0.1 s .. 2 s) with and without the class C profile
  (seed 1, 0.24 m tyre patch): the cost of the profile alone (the issue's target: <= 1.3x);
* default approach: examples/profiles/paper_iso_c.toml (t_start from the approach, -2.49 s) with and
  without its profile on that same grid, and a plain NumPy Newmark loop for the same system written
  here (benchmarks/peers.py's dense absolute matrices plus the profile's loads k r + c r' z' on each
  oscillator and on the deck, r and r' from Profile.elevation), timed in the same run; its midspan
  deflection is compared with movosc's;
* where the extra time goes: Profile.values at every node of every contact (what the engines call)
  against Profile.elevation three times (the bit-identical definition).

Writes out/bench/profiles.json. Timings are figures, not assertions.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import os
import time
import warnings
from pathlib import Path

import numpy as np
from movosc.runtime import Scenario, simulate
from movosc.runtime.engines import grid as grid_mod
from movosc.runtime.model.paper import PAPER
from movosc.runtime.model.profiles import Flat
from movosc.runtime.model.validation import ScenarioWarning

from . import peers

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "profiles" / "paper_iso_c.toml"
ISO_C = {"kind": "iso8608", "class": "C", "seed": 1, "contact_length": 0.24}


def _median(f, runs: int) -> float:
    f()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return sorted(times)[len(times) // 2]


def _quiet(fun, *a, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        return fun(*a, **kw)


def numpy_newmark_profile(s: Scenario, beta: float = 0.25, gamma: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Dense NumPy Newmark of the paper's absolute formulation with the profile's loads; (t, x)."""
    g = grid_mod.for_scenario(s)
    t, events = g.t, g.events
    M = peers.AbsoluteMatrices(s)
    L = M.L
    z = np.array([[law.z(tt, L) for law in M.laws] for tt in t])
    zd = np.array([[law.zd(tt) for law in M.laws] for tt in t])
    r, dr = s.profile.elevation(z.ravel(), 0).reshape(z.shape), s.profile.elevation(z.ravel(), 1).reshape(z.shape)
    load = M.k * r + M.c * dr * zd                   # extra compression force of each contact spring-dashpot [N]
    nv = M.n_v
    s_m = 1.0 / np.sqrt(M.m)

    def system(i: int, after: bool):
        chi = peers._window(M, t, i, after)
        c, k, p = M(t[i], chi)
        Phi = M.amp * np.sin(np.outer(M.j, z[i]) * np.pi / L)
        p = p.copy()
        p[:nv] -= s_m * load[i]                      # on the mass-normalised oscillator rows
        p[nv:] += Phi @ (chi * load[i])              # pressed into the deck through the modes
        return c, k, p

    X, _, _ = peers.newmark_loop(t, events, M.initial_state(), system, beta, gamma)
    return t, X


def run(out: Path | None = None, runs: int = 7) -> dict:
    data = copy.deepcopy(PAPER)
    smooth = Scenario.from_dict(data)
    rough = _quiet(Scenario.from_dict, {**data, "profile": dict(ISO_C)})     # explicit t_start: a warned start
    example = _quiet(Scenario.from_toml, EXAMPLE)
    example_smooth = dataclasses.replace(example, profile=Flat())
    res: dict = {"load_before": os.getloadavg()}
    for key, (a, b) in {"same_grid": (smooth, rough), "default_approach": (example_smooth, example)}.items():
        ta = _median(lambda: _quiet(simulate, a), runs)
        tb = _median(lambda: _quiet(simulate, b), runs)
        res[key] = {"nodes": int(grid_mod.for_scenario(b).t.size), "t_start": b.analysis.t_start,
                    "smooth_s": ta, "profile_s": tb, "ratio": tb / ta}
        print(f"{key:<17} {res[key]['nodes']:6d} nodes: smooth {ta * 1e3:7.1f} ms, ISO C {tb * 1e3:7.1f} ms, "
              f"ratio {tb / ta:.2f} (target <= 1.3)")
    t0 = time.perf_counter()
    t_np, X = numpy_newmark_profile(example)
    t_peer = time.perf_counter() - t0
    mov = _quiet(simulate, example)
    mid = np.sin(np.outer(np.arange(1, example.n_modes + 1), [0.5]) * np.pi).ravel() * np.sqrt(
        2 / (example.beam.mass_per_length * example.beam.length))
    u_np = X[:, len(example.vehicles):] @ mid
    res["numpy_newmark_profile"] = {"s": t_peer, "ratio_to_movosc": t_peer / res["default_approach"]["profile_s"],
                                    "max_abs_diff_u_mid_m": float(np.max(np.abs(u_np - mov.u_mid))),
                                    "max_abs_u_mid_m": float(np.max(np.abs(mov.u_mid)))}
    print(f"plain NumPy Newmark with the profile: {t_peer:.2f} s ({t_peer / res['default_approach']['profile_s']:.0f} x "
          f"movosc); max |u_mid difference| {res['numpy_newmark_profile']['max_abs_diff_u_mid_m']:.2e} m")
    p = example.profile
    L = example.bridge.length
    z = np.concatenate([ref.law.z(grid_mod.for_scenario(example).t, L) for ref in example.contacts])
    t_values = _median(lambda: p.values(z), runs)
    t_elev = _median(lambda: [p.elevation(z, k) for k in range(3)], 2)
    res["profile_evaluation"] = {"points": int(z.size), "values_s": t_values, "elevation_x3_s": t_elev,
                                 "share_of_profile_run": t_values / res["default_approach"]["profile_s"]}
    print(f"profile at every node of every contact ({z.size} points): Profile.values {t_values * 1e3:.1f} ms "
          f"({t_values / res['default_approach']['profile_s']:.0%} of the profile run), elevation x 3 "
          f"{t_elev * 1e3:.1f} ms")
    res["load_after"] = os.getloadavg()
    print(f"load average before {res['load_before']}, after {res['load_after']}")
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "profiles.json").write_text(json.dumps(res, indent=1) + "\n")
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    run(a.out, a.runs)


if __name__ == "__main__":
    main()
