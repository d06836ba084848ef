"""parallel_figures.draw: every job drawn once, the odd ones (or those asked) by a forked child, failures
redrawn here."""

from __future__ import annotations

import os
import sys

import pytest
from movosc.runtime.outputs import parallel_figures

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork and /proc are Linux's")


def _jobs(tmp_path, fail_in_child: int | None = None):
    parent = os.getpid()

    def job(i):
        def run():
            if i == fail_in_child and os.getpid() != parent:
                raise RuntimeError("a figure that fails in the child")
            path = tmp_path / f"fig{i}.txt"
            path.write_text(str(os.getpid()))
            return {f"fig_{i}": path}
        return run

    return [job(i) for i in range(5)]


def test_the_odd_jobs_are_drawn_by_a_child_and_every_path_comes_back_in_order(tmp_path, monkeypatch):
    import matplotlib.figure  # noqa: F401  (draw forks only once matplotlib is loaded)

    monkeypatch.setattr(parallel_figures, "single_threaded", lambda: True)
    paths = parallel_figures.draw(_jobs(tmp_path))
    assert list(paths) == [f"fig_{i}" for i in range(5)]
    pids = [int(paths[f"fig_{i}"].read_text()) for i in range(5)]
    assert all(pids[i] == os.getpid() for i in (0, 2, 4))
    assert all(pids[i] != os.getpid() for i in (1, 3))


def test_a_job_failing_in_the_child_is_drawn_again_here(tmp_path, monkeypatch):
    import matplotlib.figure  # noqa: F401

    monkeypatch.setattr(parallel_figures, "single_threaded", lambda: True)
    paths = parallel_figures.draw(_jobs(tmp_path, fail_in_child=3))
    assert sorted(paths) == [f"fig_{i}" for i in range(5)]
    assert int(paths["fig_3"].read_text()) == os.getpid()


def test_a_threaded_process_draws_everything_itself(tmp_path, monkeypatch):
    monkeypatch.setattr(parallel_figures, "single_threaded", lambda: False)
    paths = parallel_figures.draw(_jobs(tmp_path))
    assert {int(p.read_text()) for p in paths.values()} == {os.getpid()}


def test_the_fork_draws_the_share_it_is_given(tmp_path, monkeypatch):
    import matplotlib.figure  # noqa: F401

    monkeypatch.setattr(parallel_figures, "single_threaded", lambda: True)
    paths = parallel_figures.draw(_jobs(tmp_path), child={0})
    assert list(paths) == [f"fig_{i}" for i in range(5)]
    pids = [int(paths[f"fig_{i}"].read_text()) for i in range(5)]
    assert pids[0] != os.getpid() and pids[1:] == [os.getpid()] * 4
