"""Independent figures drawn by two processes: a fork draws its share (every other one unless told).

A figure job is a callable returning {key: path} that writes its PNG. `draw(jobs)` forks once when
that is safe (Linux, exactly one OS thread: a plain fork of a threaded process could copy a lock
another thread holds) and matplotlib is already loaded (else the child would load it again); the
child draws its share (the odd jobs unless told) and sends their paths through a pipe, this process
draws the rest.
If the fork or the child fails, this process draws what is missing (the same files). Used by the
`movosc run` figure helper and by the sweep's figures.
"""

from __future__ import annotations

import os
import pickle
import sys
from collections.abc import Callable
from pathlib import Path

Job = Callable[[], dict]


def single_threaded() -> bool:
    """True when this process has exactly one OS thread (/proc/self/task); False when it cannot tell."""
    try:
        return len(os.listdir("/proc/self/task")) == 1
    except OSError:
        return False


def draw(jobs: list[Job], child: set[int] | None = None) -> dict:
    """Every job's {key: path}, in job order. child: the indices of the jobs the fork draws (default
    the odd ones; a fork's figure costs up to 1.5 times the same in this process, its pages being
    copied on first write)."""
    child = set(range(1, len(jobs), 2)) if child is None else set(child)
    pid = -1
    if len(jobs) > 1 and child and "matplotlib.figure" in sys.modules and single_threaded():
        try:
            r, w = os.pipe()
            pid = os.fork()
        except OSError:
            pid = -1
    if pid == 0:                                 # the child: its share, then the paths through the pipe
        os.close(r)
        code = 1
        try:
            mine = {i: job() for i, job in enumerate(jobs) if i in child}
            with os.fdopen(w, "wb") as fh:
                fh.write(pickle.dumps({i: {k: str(v) for k, v in p.items()} for i, p in mine.items()}))
            code = 0
        finally:
            os._exit(code)
    done = {i: job() for i, job in enumerate(jobs) if pid < 0 or i not in child}
    if pid > 0:
        os.close(w)
        with os.fdopen(r, "rb") as fh:
            reply = fh.read()
        _, status = os.waitpid(pid, 0)
        if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0 and reply:
            done.update({i: {k: Path(v) for k, v in p.items()} for i, p in pickle.loads(reply).items()})
    for i, job in enumerate(jobs):
        if i not in done:
            done[i] = job()
    return {k: v for i in sorted(done) for k, v in done[i].items()}


def preload() -> None:
    """Load matplotlib's Agg canvas and warm its font and PNG writer (run in a thread while a study
    computes, so that its figures need not wait for the import)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.figure

    fig = matplotlib.figure.Figure(figsize=(1, 1))
    fig.text(0.5, 0.5, "movosc 0123456789 [kN]")
    fig.savefig(io.BytesIO(), format="png")
