"""`make bench`: speed and scaling benchmarks of movosc against plain NumPy and SciPy peers (not tests).

Every engine runs on one thread: the compiled engine is single-threaded, and on a shared machine a
multi-threaded BLAS spinning against other processes measures the contention, not the method.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
