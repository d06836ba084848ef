"""`movosc run`'s figures drawn by a helper process that loaded matplotlib while the run computed.

(A top-level module: importing it must not load NumPy, CasADi or the runtime, which the fork precedes.)

Importing matplotlib takes about as long as the rest of a `movosc run` of the paper example
(0.47 s against 0.55 s on the development machine), so drawn in the same process the figures at
least double the command's time. The launcher therefore forks a helper at its very start, before
NumPy and CasADi load (`start`); the helper imports matplotlib and movosc's outputs while the
parent imports, simulates and writes its data files, then receives the run (scenario and
trajectory, pickled through a pipe), rebuilds the Result and draws the figures
(`Result.figure_jobs`), half of them in a second process forked from it (`_draw`: two cores draw
four figures in the time of two; matplotlib is loaded and its font warmed before the fork, so
both halves have them). The parent waits for it (`render`). Linux only (fork before any thread exists); anywhere else,
with MOVOSC_FIGURE_PROCESS=0, or if the helper fails, the parent draws the figures itself.
"""

from __future__ import annotations

import os
import pickle
import sys

_HELPER: tuple[int, int, int] | None = None     # (pid, write end to the helper, read end of its reply)


def start() -> None:
    """Fork the helper (call before heavy imports); a no-op where it cannot or should not run."""
    global _HELPER
    if _HELPER is not None or not sys.platform.startswith("linux") or os.environ.get("MOVOSC_FIGURE_PROCESS") == "0":
        return
    try:
        job_r, job_w = os.pipe()
        reply_r, reply_w = os.pipe()
        pid = os.fork()
    except OSError:
        return
    if pid:                                      # the parent: keep the job's write end, the reply's read end
        os.close(job_r)
        os.close(reply_w)
        _HELPER = (pid, job_w, reply_r)
        return
    os.close(job_w)
    os.close(reply_r)
    code = 1
    try:
        code = _serve(job_r, reply_w)
    except BaseException:                        # never a traceback from the helper: the parent draws instead
        code = 1
    finally:
        os._exit(code)


def _serve(job_r: int, reply_w: int) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import io

    import matplotlib.figure  # (the slow part, done while the parent computes)

    from .runtime.outputs import results

    fig = matplotlib.figure.Figure(figsize=(1, 1))  # load the font, glyphs and PNG writer while the parent computes
    fig.text(0.5, 0.5, "movosc 0123456789 [kN]")
    fig.savefig(io.BytesIO(), format="png")

    with os.fdopen(job_r, "rb") as fh:
        data = fh.read()
    if not data:                                 # the parent ended without figures (an error, --no-figures)
        return 0
    payload = pickle.loads(data)
    result = results.Result.rebuild(**payload["run"])
    paths = _draw(result.figure_jobs(payload["out"]))
    with os.fdopen(reply_w, "wb") as fh:
        fh.write(pickle.dumps({k: str(v) for k, v in paths.items()}))
    return 0


def _draw(jobs: list) -> dict:
    """Every job's {key: path}: the odd ones in a forked child, the even ones here; all here if the
    fork or the child fails (the child's files are then drawn again, the same)."""
    try:
        r, w = os.pipe()
        pid = os.fork()
    except OSError:
        pid = -1
    if pid == 0:                                 # the child: its share, then the paths through the pipe
        os.close(r)
        code = 1
        try:
            mine = {i: job() for i, job in enumerate(jobs) if i % 2}
            with os.fdopen(w, "wb") as fh:
                fh.write(pickle.dumps({i: {k: str(v) for k, v in p.items()} for i, p in mine.items()}))
            code = 0
        finally:
            os._exit(code)
    done = {i: job() for i, job in enumerate(jobs) if pid < 0 or i % 2 == 0}
    if pid > 0:
        os.close(w)
        with os.fdopen(r, "rb") as fh:
            reply = fh.read()
        _, status = os.waitpid(pid, 0)
        if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0 and reply:
            from pathlib import Path

            done.update({i: {k: Path(v) for k, v in p.items()} for i, p in pickle.loads(reply).items()})
    for i, job in enumerate(jobs):
        if i not in done:
            done[i] = job()
    return {k: v for i in sorted(done) for k, v in done[i].items()}


def render(result, out) -> dict | None:
    """The figure paths drawn by the helper, or None when there is no helper or it failed."""
    global _HELPER
    if _HELPER is None:
        return None
    pid, job_w, reply_r = _HELPER
    _HELPER = None
    try:
        with os.fdopen(job_w, "wb") as fh:
            fh.write(pickle.dumps({"run": result.rebuild_data(), "out": str(out)}))
        with os.fdopen(reply_r, "rb") as fh:
            reply = fh.read()
        _, status = os.waitpid(pid, 0)
        if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0 and reply:
            from pathlib import Path

            return {k: Path(v) for k, v in pickle.loads(reply).items()}
    except (OSError, pickle.PickleError, EOFError, TypeError, AttributeError):
        pass
    return None


def stop() -> None:
    """Let an unused helper end (it reads end-of-file and exits)."""
    global _HELPER
    if _HELPER is None:
        return
    pid, job_w, reply_r = _HELPER
    _HELPER = None
    for fd in (job_w, reply_r):
        try:
            os.close(fd)
        except OSError:
            pass
    try:
        os.waitpid(pid, 0)
    except OSError:
        pass
