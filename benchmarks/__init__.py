"""`make bench`: speed and scaling benchmarks of movosc against plain NumPy and SciPy peers (not tests).

The process is set up as the `movosc` command and every sweep worker set themselves up
(launcher.py), so the figures are what a user of the command gets and what a script gets after the
same two lines (README, "The process"):
- every engine runs on one thread: the compiled engine is single-threaded, and on a shared machine a
  multi-threaded BLAS spinning against other processes measures the contention, not the method;
- freed memory is kept for reuse (runtime/engines/memory.py): without it each run faults its
  arrays' pages in afresh (the paper example's simulate() 4.9 ms instead of 3.3 ms here; the NumPy
  peers gain from it too).
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from movosc.runtime.engines.memory import reuse_freed_memory  # noqa: E402

reuse_freed_memory()
