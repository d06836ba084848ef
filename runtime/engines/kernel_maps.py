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
import threading
from pathlib import Path

import numpy as np

from ... import generated
from . import native

SIZES = (8, 32, 128, 256, 512, 1024, 2048, 4096)   # pairs per compiled map (padding wastes at most 3/4, and at
                                                    # most 1/2 above 128; a pair costs 40 ns); more than 4096: several calls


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


def evaluate(kernel: str, inputs: list) -> list[np.ndarray]:
    """The kernel's outputs (one flat array each) at the pairs of scalar inputs: equal-length arrays,
    or numbers, which hold for every pair."""
    lib = library(kernel)
    K = next((int(np.size(a)) for a in inputs if np.ndim(a)), 1)
    if not lib.native:                       # no compiler: the virtual machine's map, in one call
        res = generated.mapped(kernel, K)(*[np.broadcast_to(np.asarray(a, dtype=float), K).reshape(1, K)
                                            for a in inputs])
        res = res if isinstance(res, (list, tuple)) else [res]
        return [np.asarray(r).ravel() for r in res]
    big = SIZES[-1]
    if K <= big:                             # one call, on memory bound to the buffer once
        size = next(s for s in SIZES if s >= K)
        args, out, ev = _bound(lib, kernel, size, len(inputs))
        _fill(args, inputs, K)
        ev()
        return [o[:K].copy() for o in out]
    n = -(-K // big) * big                   # padded length: several calls of the largest map
    args = [np.empty(n) for _ in inputs]
    _fill(args, inputs, K)
    n_out = lib.functions[f"{kernel}_pairs_{big}"].n_out()
    out = [np.empty(n) for _ in range(n_out)]
    buf, ev = lib.buffer(f"{kernel}_pairs_{big}")
    for k in range(0, n, big):
        views = [memoryview(a[k:k + big]) for a in args] + [memoryview(o[k:k + big]) for o in out]
        for j in range(len(args)):
            buf.set_arg(j, views[j])
        for j in range(n_out):
            buf.set_res(j, views[len(args) + j])
        ev()
    return [o[:K] for o in out]


def _fill(args: list[np.ndarray], inputs: list, K: int) -> None:
    """The inputs into the padded argument arrays: arrays then copies of their last value, numbers
    everywhere."""
    for a, x in zip(args, inputs):
        if np.ndim(x):
            a[:K] = x
            a[K:] = a[K - 1] if K else 0.0
        else:
            a[:] = x


def _bound(lib: native.Library, kernel: str, size: int, n_in: int):
    """(argument arrays, result arrays, evaluate) of the map of `size` pairs, bound to a buffer of its
    own once per library and thread (setting the pointers cost 3 us each, 7 a call)."""
    name = f"{kernel}_pairs_{size}"
    bound = lib.__dict__.setdefault("_buffers", {})
    key = ("bound", name, threading.get_ident())
    if key not in bound:
        buf, ev = lib.functions[name].buffer()
        args = [np.empty(size) for _ in range(n_in)]
        out = [np.empty(size) for _ in range(lib.functions[name].n_out())]
        for j, a in enumerate(args):
            buf.set_arg(j, memoryview(a))
        for j, o in enumerate(out):
            buf.set_res(j, memoryview(o))
        bound[key] = (args, out, buf, ev)     # the buffer is kept with the memory it points to
    args, out, _, ev = bound[key]
    return args, out, ev
