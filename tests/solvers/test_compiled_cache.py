"""Kernels of two part sets, each compiled and cached by a process of its own, then both loaded
from the cache into a third (solvers/compiled.py, ``_twin_tag``). Before the twins' names carried
their part set, the third process crashed (a segfault, or "In 'NRT_adapt_ndarray_to_python',
'descr' is NULL"): a user who ran an ideal batch one day and a real-gas one the next could not
run both in one script. About 90 s: both kernels compile on an empty cache."""

from __future__ import annotations

import os
import subprocess
import sys

SNIPPET = """
import sys
import numpy as np
from pneulaunch import load_config
from pneulaunch.designs import simulate_batch
cases = {"core": ["leakage.gap_flow_coefficient=0"], "real": ["cylinder.gas_model=real"]}
for name in sys.argv[1:]:
    config = load_config(preset="minirobot", overrides=cases[name])
    result = simulate_batch(config, {"valve.area": np.linspace(5e-5, 1e-4, 3)})
    print(name, list(result.outcome), flush=True)
"""


def run(cache: str, *names: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PNEULAUNCH_CACHE_DIR": cache}
    return subprocess.run(
        [sys.executable, "-c", SNIPPET, *names], env=env, capture_output=True, text=True, timeout=900
    )


def test_two_part_sets_cached_apart_load_together(tmp_path):
    cache = str(tmp_path / "cache")
    alone = [run(cache, name) for name in ("core", "real")]  # each compiles and caches its own
    assert [r.returncode for r in alone] == [0, 0], [r.stderr[-2000:] for r in alone]
    together = run(cache, "core", "real")
    assert together.returncode == 0, together.stderr[-2000:]
    assert together.stdout.splitlines() == [r.stdout.strip() for r in alone]
    assert "exited" in together.stdout
