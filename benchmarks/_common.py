"""What the benchmarks share with the tests: the batch solver's validation envelope, random
designs within it and the comparison with the reference (defined once, in tests/helpers.py)."""

from __future__ import annotations

import importlib.util
import statistics
import time
from pathlib import Path

_path = Path(__file__).resolve().parents[1] / "tests" / "helpers.py"
_spec = importlib.util.spec_from_file_location("pneulaunch_test_helpers", _path)
assert _spec is not None and _spec.loader is not None
_helpers = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_helpers)

VALIDATION_BOUNDS = _helpers.VALIDATION_BOUNDS
compare_with_reference = _helpers.compare_with_reference
design_config = _helpers.design_config
random_designs = _helpers.random_designs


def median(function, repeat: int) -> float:
    """The median wall time [s] of ``repeat`` calls of ``function``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


__all__ = ["VALIDATION_BOUNDS", "compare_with_reference", "design_config", "median", "random_designs"]
