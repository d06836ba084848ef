"""The compiled engine (runtime/compiled.py) gives the reference engine's numbers; its build cache.

Agreement bound: both engines solve the same Newmark equations, built from the same kernels, at
the same nodes; they differ only in the order of the floating-point operations (a dense LU solve
against elimination + Woodbury, kernels summed in another order). Round-off of ~eps cond(S)
per step, carried along by a stable scheme over ~5000 steps, gives the ~1e-14 relative
differences observed; the tests allow REL = 1e-11 of each quantity's largest magnitude. A wrong
coefficient, a missed jump or a slot mix-up gives differences of order 1e-3 or more.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from movosc.runtime import (
    Analysis,
    Beam,
    Oscillator,
    Result,
    Scenario,
    TimeLaw,
    simulate,
)
from movosc.runtime.cli import main
from movosc.runtime.engines import compiled, native, rolling, slots
from movosc.runtime.engines import grid as grid_mod
from movosc.runtime.engines import reference as newmark
from movosc.runtime.engines.assembly import System

REL = 1e-11
PAPER_BEAM = Beam(27.5, 2500.0, 3.5e10, 0.954, 0.355, 0.02)
HEAVY = dict(mass=9840.0, stiffness=7.07e6, damping=5.28e4)
LIGHT = dict(mass=3280.0, stiffness=6.54e6, damping=1.46e4)
VARIANTS = [("absolute", "exact", None), ("relative", "exact", None), ("relative", "gauss", 0.02),
            ("relative", "none", None)]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A private build cache for this module (each structure is compiled once per test session)."""
    return tmp_path_factory.mktemp("movosc-cache")


def _grid(s: Scenario):
    return grid_mod.for_scenario(s)


def _run_both(s: Scenario, formulation: str, impulses: str, ratio, cache):
    system = System(s, formulation)
    g = _grid(s)
    sigma = None if ratio is None else ratio * s.beam.length
    ref = newmark.integrate(system, g, impulses, sigma, s.analysis.newmark_beta, s.analysis.newmark_gamma)
    fast = compiled.integrate(system, g, impulses, sigma, s.analysis.newmark_beta, s.analysis.newmark_gamma,
                              cache_dir=cache)
    return ref, fast


def _forces(system: System, traj) -> np.ndarray:
    return Result(system.scenario, system.formulation, "exact", None, system, traj).forces


def _assert_same(ref, fast):
    assert np.array_equal(ref.t, fast.t)
    for name in ("x", "v", "a"):
        r, f = getattr(ref, name), getattr(fast, name)
        assert np.abs(f - r).max() <= REL * np.abs(r).max(), name
    assert sorted(ref.left) == sorted(fast.left)
    for j, name in enumerate(("v_left", "a_left")):
        r = np.array([ref.left[k][j] for k in sorted(ref.left)])
        f = np.array([fast.left[k][j] for k in sorted(ref.left)])
        assert np.abs(f - r).max() <= REL * np.abs(r).max(), name


@pytest.mark.parametrize("formulation,impulses,ratio", VARIANTS)
def test_compiled_engine_matches_reference_on_the_paper_example(formulation, impulses, ratio, cache):
    """Section 5 example, both formulations, every impulse treatment: trajectories and left limits."""
    ref, fast = _run_both(Scenario.paper_example(), formulation, impulses, ratio, cache)
    _assert_same(ref, fast)


def _spaced_train(n: int, spacing: float, modes: int, t_end: float) -> Scenario:
    speed = 26.1
    oscs = [Oscillator(law=TimeLaw(entry_time=i * spacing / speed, speed=speed), **(HEAVY if i % 2 else LIGHT))
            for i in range(n)]
    return Scenario(PAPER_BEAM, tuple(oscs), Analysis(modes=modes, t_start=-0.05, t_end=t_end))


@pytest.mark.parametrize("formulation,impulses,ratio", VARIANTS[:3])
def test_engine_with_reused_slots_matches_reference(formulation, impulses, ratio, cache):
    """Five oscillators 15 m apart share two slots (so slots are reused and the free-vibration bank
    runs after each exit); the forces the compiled step reports equal the reference's outputs."""
    s = _spaced_train(5, 15.0, 3, 3.5)
    g = _grid(s)
    sigma = None if ratio is None else ratio * s.beam.length
    plan = slots.plan(s, g, sigma if impulses == "gauss" else None)
    assert plan.n_slots[0] < len(s.oscillators)
    assert (plan.hold < g.t.size - 1).sum() >= 2        # oscillators that give up their slot: the bank
    ref, fast = _run_both(s, formulation, impulses, ratio, cache)
    _assert_same(ref, fast)
    system = System(s, formulation)
    fr, ff = _forces(system, ref), fast.forces
    assert np.abs(ff - fr).max() <= REL * np.abs(fr).max()


@pytest.mark.parametrize("formulation", ["absolute", "relative"])
def test_compiled_engine_matches_reference_through_a_stop_and_a_start(formulation, cache):
    """A braking oscillator stops on the deck and an accelerating one starts from rest on the
    approach: rest instants are grid nodes where z'' jumps (one-sided limits without crossings)."""
    braking = Oscillator(law=TimeLaw(entry_time=0.0, speed=10.0, acceleration=-4.0), **HEAVY)   # stops at 12.5 m
    starting = Oscillator(law=TimeLaw(entry_time=1.0, speed=4.0, acceleration=4.0), **LIGHT)   # at rest until 0 s
    s = Scenario(PAPER_BEAM, (braking, starting), Analysis(modes=3, t_start=-0.1, t_end=3.2))
    assert len(s.rest_instants()) == 2
    ref, fast = _run_both(s, formulation, "exact", None, cache)
    _assert_same(ref, fast)


def test_auto_engine_is_the_compiled_one_and_returns_the_same_result(cache):
    s = Scenario.paper_example().replace(t_end=0.6)
    auto = simulate(s, "relative", "exact", cache_dir=cache)
    ref = simulate(s, "relative", "exact", engine="reference")
    assert isinstance(auto, Result) and auto.engine == "compiled" and ref.engine == "reference"
    assert auto.summary()["run"]["engine"] == "compiled"
    assert np.abs(auto.u_mid - ref.u_mid).max() <= REL * np.abs(ref.u_mid).max()
    assert np.abs(auto.forces - ref.forces).max() <= REL * np.abs(ref.forces).max()
    assert np.abs(auto.forces_left[1] - ref.forces_left[1]).max() <= REL * np.abs(ref.forces_left[1]).max()


def _one(modes: int = 2, n: int = 1, **law) -> Scenario:
    oscs = tuple(Oscillator(law=TimeLaw(entry_time=0.2 + 2.0 * i, speed=31.0, **law), **LIGHT) for i in range(n))
    return Scenario(PAPER_BEAM, oscs, Analysis(modes=modes, t_start=-0.1, t_end=1.2))


def test_cache_reuses_an_unchanged_structure_and_rebuilds_a_changed_one(tmp_path, monkeypatch):
    """The key holds the structure (formulation, modes, vehicle kinds and slots, the bridge's mode kernel)
    and the engine sources; vehicle data, speeds and the time span are run-time inputs."""
    def entries():
        return sorted(p.name for p in tmp_path.iterdir() if (p / native.LIBRARY).exists())

    first = compiled.prepare(_one(), "absolute", cache_dir=tmp_path)
    assert first.built and first.native and len(entries()) == 1
    again = compiled.prepare(_one(), "absolute", cache_dir=tmp_path)
    assert not again.built and again.path == first.path
    # different masses, speeds and span, same structure: the cached build runs it
    s = Scenario(dataclasses.replace(PAPER_BEAM, length=30.0), (Oscillator(law=TimeLaw(entry_time=0.1, speed=20.0),
                                                                            **HEAVY),),
                 Analysis(modes=2, t_start=-0.1, t_end=1.5))
    assert not compiled.prepare(s, "absolute", cache_dir=tmp_path).built
    compiled.integrate(System(s, "absolute"), _grid(s), cache_dir=tmp_path)
    assert len(entries()) == 1
    assert compiled.prepare(_one(modes=3), "absolute", cache_dir=tmp_path).built       # more modes
    assert compiled.prepare(_one(), "relative", cache_dir=tmp_path).built              # other formulation
    two = Scenario(PAPER_BEAM, _one().oscillators + (Oscillator(law=TimeLaw(entry_time=0.3, speed=31.0), **HEAVY),),
                   Analysis(modes=2, t_start=-0.1, t_end=1.2))
    assert compiled.prepare(two, "absolute", cache_dir=tmp_path).built                 # more slots
    monkeypatch.setattr(rolling, "source_digest", lambda: "edited engine sources")
    assert compiled.prepare(_one(), "absolute", cache_dir=tmp_path).built              # the engine code changed
    assert len(entries()) == 5


def test_without_a_compiler_the_virtual_machine_gives_the_same_numbers(tmp_path, monkeypatch, cache):
    s = Scenario.paper_example().replace(t_end=0.6)
    system = System(s, "relative")
    g = _grid(s)
    native_run = compiled.integrate(system, g, "exact", cache_dir=cache)
    monkeypatch.setenv("MOVOSC_CC", "none")
    native._NOTICED.clear()
    with pytest.warns(native.CompilerNotice, match="no C compiler"):
        lib = compiled.prepare(s, "relative", cache_dir=tmp_path)
    assert not lib.native and not any(tmp_path.iterdir())
    vm_run = compiled.integrate(system, g, "exact", lib=lib)
    _assert_same(native_run, vm_run)


def test_cli_engine_option_selects_the_engine(tmp_path, monkeypatch, cache, capsys):
    monkeypatch.setenv("MOVOSC_CACHE_DIR", str(cache))
    out = {}
    for engine in ("reference", "compiled"):
        code = main(["run", "--formulation", "relative", "--t-end", "0.4", "--engine", engine,
                     "--out", str(tmp_path / engine), "--no-figures"])
        assert code == 0
        summary = json.loads((tmp_path / engine / "summary.json").read_text())
        assert summary["run"]["engine"] == engine
        out[engine] = np.load(tmp_path / engine / "history.npz")
    assert f"{engine} engine" in capsys.readouterr().out
    for key in ("u_mid", "forces"):
        r, f = out["reference"][key], out["compiled"][key]
        assert np.abs(f - r).max() <= REL * np.abs(r).max()


def test_slot_plan_covers_every_coupled_node_and_never_double_books_a_slot():
    s = _spaced_train(9, 6.0, 3, 2.6)
    g = _grid(s)
    act = slots.coupled_nodes(s, g)
    plan = slots.plan(s, g)
    n_slots = plan.n_slots[0]
    for i in range(len(s.oscillators)):
        idx = np.flatnonzero(act[:, i])
        assert plan.first[i] == idx[0] and plan.last[i] == idx[-1]
    for sl in range(n_slots):
        spans = sorted((plan.first[i], plan.last[i], plan.hold[i]) for i in range(len(s.oscillators))
                       if plan.slot[i] == sl)
        assert all(a[1] <= a[2] < b[0] for a, b in zip(spans, spans[1:]))   # held up to the next occupant
        assert spans[-1][2] == g.t.size - 1
    # no slot to spare (greedy colouring of intervals is optimal): somewhere all are held at once;
    # and at 6 m spacing at most ceil(27.5 / 6) + 1 oscillators can touch the span together
    held = np.zeros(g.t.size, dtype=int)
    for i in plan.occupants(0):
        held[plan.first[i]:plan.last[i] + 1] += 1
    assert held.max() == n_slots
    assert n_slots <= math.ceil(s.beam.length / 6.0) + 1 < len(s.oscillators)


def test_cache_keeps_the_most_recently_used_builds(tmp_path, monkeypatch):
    monkeypatch.setattr(native, "MAX_ENTRIES", 2)
    a = compiled.prepare(_one(modes=1), cache_dir=tmp_path)
    compiled.prepare(_one(modes=2), cache_dir=tmp_path)
    native._REMEMBERED.clear()                                                   # as a new process would
    assert not compiled.prepare(_one(modes=1), cache_dir=tmp_path).built      # a used again: most recent
    compiled.prepare(_one(modes=3), cache_dir=tmp_path)                        # evicts the 2-mode build
    left = sorted(p for p in tmp_path.iterdir() if (p / native.LIBRARY).exists())
    assert len(left) == 2 and a.path in left
