"""Memory a call allocates, traced (``tracemalloc``): the peak of a second call, the first having loaded
the imports and caches it needs."""

from __future__ import annotations

import tracemalloc
from collections.abc import Callable


def peak_of(function: Callable[[], object]) -> int:
    function()  # once before: imports and caches are not what is measured
    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
