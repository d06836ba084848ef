"""Generated point kernels compiled as maps, for outputs that evaluate them at many points.

The outputs (envelopes, the quasi-static reference, probes) ask a kernel such as
`movosc_mode_shape` for its values at hundreds of (mode, point) pairs per run. Mapped in the CasADi
virtual machine that costs 0.4-0.8 us a pair (0.4 ms for 200 points on 5 modes, a tenth of a sweep
case). Here the generated kernel, unchanged, is mapped over SIZES pairs (a loop in C), compiled
with the engine's compiler and cached like the engine (`native.load`, keyed by the kernel
manifest); a call pads the pairs up to the next size with copies of the last (a pure function: the
padding's values are dropped), so any number of pairs costs one or a few calls. The values are the
virtual machine's to the bit (the same operations; tests/test_bridges_kernels.py). Without a
compiler the virtual machine's map is used.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ... import generated
from . import native

SIZES = (8, 64, 512, 4096)   # pairs per compiled map; more than the largest take several calls


def library(kernel: str) -> native.Library:
    """The compiled maps of `kernel` (named f"{kernel}_pairs_{n}", n in SIZES), loaded once per
    process, cache folder and compiler (native.remembered)."""
    prefix = f"{kernel}_pairs"

    def load() -> native.Library:
        key = {"engine": "movosc-kernel-maps", "kernel": kernel, "sizes": list(SIZES),
               "source": hashlib.sha256(Path(__file__).read_bytes()).hexdigest(),   # this module shapes the maps
               "kernels": generated.verify().get("files")}

        def build():
            f = generated.load(kernel)
            return [f.map(f"{prefix}_{n}", "serial", n, [], []) for n in SIZES]

        return native.load(key, [f"{prefix}_{n}" for n in SIZES], build)

    memo = ("kernel-maps", kernel, str(native.cache_root()), tuple(native.compiler() or ()))
    return native.remembered(memo, load)


def evaluate(kernel: str, inputs: list[np.ndarray]) -> list[np.ndarray]:
    """The kernel's outputs (one flat array each) at the pairs of scalar inputs (equal-length arrays)."""
    lib = library(kernel)
    K = int(np.size(inputs[0]))
    if not lib.native:                       # no compiler: the virtual machine's map, in one call
        res = generated.mapped(kernel, K)(*[np.reshape(np.asarray(a, dtype=float), (1, K)) for a in inputs])
        res = res if isinstance(res, (list, tuple)) else [res]
        return [np.asarray(r).ravel() for r in res]
    big = SIZES[-1]
    n = next((s for s in SIZES if s >= K), -(-K // big) * big)     # padded length
    args = [np.empty(n) for _ in inputs]
    for a, x in zip(args, inputs):
        a[:K] = x
        a[K:] = a[K - 1] if K else 0.0
    n_out = lib[f"{kernel}_pairs_{SIZES[0]}"].n_out()
    out = [np.empty(n) for _ in range(n_out)]
    size = n if n <= big else big
    buf, ev = lib.buffer(f"{kernel}_pairs_{size}")
    for k in range(0, n, size):
        views = [memoryview(a[k:k + size]) for a in args] + [memoryview(o[k:k + size]) for o in out]
        for j in range(len(args)):
            buf.set_arg(j, views[j])
        for j in range(n_out):
            buf.set_res(j, views[len(args) + j])
        ev()
    return [o[:K] for o in out]
