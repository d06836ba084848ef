"""How the compiled step scales with the modes and with the contacts on the deck (part of `make bench`).

A train of the paper's oscillators all on the deck for the whole window (no crossing, no slot
change): microseconds per step of the compiled rolls (the step itself) and of the whole
compiled.integrate (which adds the fixed cost of a run, e.g. the static start of the oscillators on
the deck, spread over a short window), and a figure of the rolls with straight-line fits, so that
"linear in modes and in contacts" can be read off.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np
from movosc.runtime.engines import compiled
from movosc.runtime.engines import grid as grid_mod
from movosc.runtime.engines.assembly import System

from . import cases as case_mod


def scaling_point(modes: int, n_on: int, spacing: float, cache: str, runs: int) -> dict:
    """n_on paper oscillators `spacing` m apart, all on the deck, on `modes` modes: us per step."""
    oscs = case_mod.train(n_on, spacing)
    t0 = (n_on - 1) * spacing / case_mod.SPEED + 1e-3
    t1 = case_mod.PAPER["beam"]["length"] / case_mod.SPEED - 1e-3    # before the first exit
    s = case_mod._scenario(modes, oscs, t0, t1, f"scaling {modes} x {n_on}")
    g = grid_mod.for_scenario(s)
    lib = compiled.prepare(s, "absolute", cache_dir=cache)
    system = System(s, "absolute")
    from .run import RollTimer

    compiled.integrate(system, g, lib=lib)
    times, rolls = [], []
    for _ in range(runs):
        with RollTimer() as rt:
            c0 = time.perf_counter()
            compiled.integrate(system, g, lib=lib)
            times.append(time.perf_counter() - c0)
        rolls.append(rt.seconds)
    us = statistics.median(times) / (g.t.size - 1) * 1e6
    roll_us = statistics.median(rolls) / (g.t.size - 1) * 1e6
    return dict(n_modes=modes, n_on_deck=n_on, steps=int(g.t.size - 1), us_per_step=round(us, 3),
                roll_us_per_step=round(roll_us, 3),
                ns_per_mode_and_oscillator=round(1e3 * roll_us / (modes * n_on), 1),
                compile_s=round(lib.build_seconds, 2) if lib.built else None)


def scaling_figure(by_modes: list[dict], by_contacts: list[dict], path: Path) -> Path:
    """us/step against modes (left) and against contacts on the deck (right), with least-squares lines."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 3.6))
    axes = fig.subplots(1, 2)
    for ax, pts, key, label in ((axes[0], by_modes, "n_modes", "modes n_b (5 oscillators on the deck)"),
                                (axes[1], by_contacts, "n_on_deck", "oscillators on the deck (20 modes)")):
        x = np.array([p[key] for p in pts], dtype=float)
        y = np.array([p["roll_us_per_step"] for p in pts])
        whole = np.array([p["us_per_step"] for p in pts])
        slope, icpt = np.polyfit(x, y, 1)
        xx = np.linspace(0, x.max() * 1.05, 50)
        ax.plot(x, y, "o", color="C0", label="compiled step (rolls)")
        ax.plot(x, whole, "x", color="0.5", label="whole integrate() per step")
        ax.plot(xx, icpt + slope * xx, "-", color="C1", lw=1, label=f"fit {icpt:.2f} + {slope:.3f} x")
        ax.set_xlabel(label)
        ax.set_ylabel("us per step")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("cost of the compiled step (absolute formulation)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
