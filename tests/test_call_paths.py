"""The call paths that keep a whole run near the engine's speed (issue 17): they must not change a bit.

Rolled chunks of any length against node-by-node steps, kernel maps bound to their buffers per
thread, the library memo that looks at the disk again, numbers kept per deck, cached span points,
and the forkserver's preload of what every sweep worker needs.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading

import casadi as ca
import numpy as np
import pytest
from movosc.runtime.engines import kernel_maps, native, rolling


def _toy_step() -> ca.Function:
    """A nonlinear step (state, u, par) -> (next, out): any node skipped, repeated or reordered shows."""
    x, u, p = ca.SX.sym("state", 2), ca.SX.sym("u", 2), ca.SX.sym("par", 2)
    nxt = ca.vertcat(ca.sin(x[0]) * p[0] + u[0] * x[1], ca.cos(x[1]) * p[1] - u[1] * x[0])
    return ca.Function("toy", [x, u, p], [nxt, x[0] * x[1] + u[0]], ["state", "u", "par"], ["next", "y"])


@pytest.fixture(scope="module")
def toy_library(tmp_path_factory):
    cache = tmp_path_factory.mktemp("toy-cache")
    prefix = "movosc_test_toy_run"
    key = {"engine": "movosc-test-toy", "chunks": list(rolling.CHUNKS), "sources": rolling.source_digest()}
    lib = native.load(key, [f"{prefix}_{n}" for n in rolling.CHUNKS],
                      lambda: rolling.chunks(_toy_step(), prefix), cache)
    return lib, prefix


@pytest.mark.parametrize("n", [1, 2, 3, 4, 29, 30, 31, 299, 300, 301, 1333, 2468])
def test_rolled_chunks_of_any_length_are_the_node_by_node_steps_to_the_bit(toy_library, n):
    """roll() sums chunks of 1000, 300, 100, 30, 10, 3 and 1 nodes; one node at a time is the truth."""
    lib, prefix = toy_library
    rng = np.random.default_rng(n)
    U = rng.uniform(-0.5, 0.5, (n, 2))
    par = np.array([0.9, 1.1])
    state0 = np.array([0.3, -0.2])
    out = [np.empty((n, 2)), np.empty((n, 1))]
    end = rolling.roll(lib, prefix, state0, U, par, out, 0)
    step = _toy_step()
    x = ca.DM(state0)
    for k in range(n):
        x, y = step(x, U[k], par)
        assert np.array_equal(out[0][k], np.asarray(x).ravel()), k
        assert out[1][k, 0] == float(y), k
    assert np.array_equal(end, np.asarray(x).ravel())


def test_kernel_maps_are_right_when_threads_call_them_together():
    """Each thread has its own bound buffer and memory (a Dask worker may run cases in threads)."""
    from movosc import generated

    rng = np.random.default_rng(7)
    inputs = [[rng.integers(1, 9, 20).astype(float), rng.uniform(0, 27.5, 20), 27.5, 1.2e4] for _ in range(4)]
    truth = [np.asarray(generated.mapped("movosc_mode_shape", 20)(j=a[0], z=a[1], l_b=27.5, rhoA=1.2e4)["phi"]).ravel()
             for a in inputs]
    bad = []

    def work(w):
        for _ in range(2000):
            phi = kernel_maps.evaluate("movosc_mode_shape", inputs[w])[0]
            if not np.array_equal(phi, truth[w]):
                bad.append(w)
                return

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)            # switch threads as often as the interpreter can
    try:
        threads = [threading.Thread(target=work, args=(w,)) for w in range(4)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    finally:
        sys.setswitchinterval(old)
    assert not bad


def test_a_remembered_library_whose_cache_entry_went_is_loaded_again(tmp_path, monkeypatch):
    from movosc.runtime import Analysis, Beam, Oscillator, Scenario, TimeLaw
    from movosc.runtime.engines import compiled

    s = Scenario(Beam(27.5, 2500.0, 3.5e10, 0.954, 0.355, 0.02),
                 (Oscillator(3280.0, 6.54e6, 1.46e4, TimeLaw(entry_time=0.2, speed=31.0)),),
                 Analysis(modes=1, t_start=-0.1, t_end=1.2))
    first = compiled.prepare(s, "absolute", cache_dir=tmp_path)
    assert first.built
    shutil.rmtree(first.path)
    monkeypatch.setattr(native, "RECHECK_SECONDS", 3600.0)
    assert not compiled.prepare(s, "absolute", cache_dir=tmp_path).built      # not looked at within the hour
    monkeypatch.setattr(native, "RECHECK_SECONDS", 0.0)
    again = compiled.prepare(s, "absolute", cache_dir=tmp_path)
    assert again.built and (again.path / native.LIBRARY).exists()


def test_per_deck_numbers_are_worked_out_once_and_an_unhashable_deck_each_time():
    from movosc.runtime.model.bridges.memo import per_deck

    calls = []

    @per_deck()
    def numbers(deck, n):
        calls.append(n)
        return n * 2

    assert numbers(("deck", 1.0), 3) == numbers(("deck", 1.0), 3) == 6 and calls == [3]
    assert numbers(["an", "unhashable", "deck"], 4) == numbers(["an", "unhashable", "deck"], 4) == 8
    assert calls == [3, 4, 4]


def test_span_points_are_cached_but_each_caller_gets_its_own_array():
    from movosc.runtime.outputs.envelopes import span_points

    z = span_points(30.0, 7, (0.0, 12.5, 30.0))
    assert np.array_equal(z, [0.0, 5.0, 10.0, 12.5, 15.0, 20.0, 25.0, 30.0])
    z[:] = -1.0                                                  # a caller writing into its array
    assert np.array_equal(span_points(30.0, 7, (0.0, 12.5, 30.0)), [0.0, 5.0, 10.0, 12.5, 15.0, 20.0, 25.0, 30.0])


def test_the_workers_forkserver_preload_loads_every_kernel_and_the_engine():
    code = ("import sys; import movosc.runtime.studies.sweep.worker_start\n"
            "from movosc import generated\n"
            "assert generated.load.cache_info().currsize == len(generated.names())\n"
            "assert 'movosc.runtime.engines.compiled' in sys.modules and 'numpy.ma' in sys.modules\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
