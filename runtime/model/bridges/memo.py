"""Numbers worked out once per deck in a process: a sweep's cases, and the runs of a script, share it."""

from __future__ import annotations

import functools
from typing import Callable


def per_deck(maxsize: int = 32) -> Callable:
    """Memoise fun(bridge, *hashable args) (functools.lru_cache); a bridge that cannot be hashed (arrays
    among its fields) is worked out at every call instead. Callers keep the results read-only."""

    def deco(fun: Callable) -> Callable:
        cached = functools.lru_cache(maxsize=maxsize)(fun)

        @functools.wraps(fun)
        def once(*args):
            try:
                return cached(*args)
            except TypeError:                  # unhashable arguments: no cache
                return fun(*args)

        once.cache_clear = cached.cache_clear
        return once

    return deco
