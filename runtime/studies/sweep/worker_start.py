"""What every sweep worker needs, imported once by the workers' forkserver (backends.PRELOAD).

Forked workers inherit it, so a worker's first case does not import the engine and the outputs
(they are imported inside functions, to keep `import movosc` light) nor load the generated
kernels: 60-90 ms per worker (half of it CPU taken from the other worker on 2 cores) moved into
the forkserver's start, which runs while the sweep's own process imports movosc.
"""

from __future__ import annotations

import numpy.ma  # noqa: F401  (np.unique, used by the envelopes' grid, imports it on first use: 14 ms)

from .... import generated
from ...engines import bank, compiled, kernel_maps  # noqa: F401
from ...outputs import design_checks, envelopes  # noqa: F401
from ...simulate import simulate  # noqa: F401
from . import case  # noqa: F401  (run_case: what a worker runs)

for _name in generated.names():
    generated.load(_name)
