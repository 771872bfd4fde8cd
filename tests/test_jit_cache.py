"""The kernel cache is checked against every kernel file of a package (smc_mm._jit_cache).

Independent truth: after a change to a CALLEE's file only, the caller must run the new code.
Numba's own per-file check keeps the caller's cache entry (its file did not change), so without
the package stamp the second process prints the old value.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

CALLER = """
from smc_mm._jit import njit

from kpkg.callee import value, OFFSET


@njit
def caller(x):
    return value(x) + OFFSET
"""

CALLEE = """
from smc_mm._jit import njit

OFFSET = {offset}


@njit
def value(x):
    return {scale} * x
"""


def _run(tmp_path) -> str:
    env = {
        **os.environ,
        "PYTHONPATH": str(tmp_path) + os.pathsep + os.environ.get("PYTHONPATH", ""),
    }
    env.pop("NUMBA_CACHE_DIR", None)
    code = "from kpkg.caller import caller; print(caller(2.0))"
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def _package(tmp_path, scale, offset) -> None:
    pkg = tmp_path / "kpkg"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "caller.py").write_text(textwrap.dedent(CALLER))
    (pkg / "callee.py").write_text(CALLEE.format(scale=scale, offset=offset))


def test_a_changed_callee_or_constant_recompiles_its_caller(tmp_path):
    _package(tmp_path, scale=3.0, offset=0.0)
    assert _run(tmp_path) == "6.0"
    assert list((tmp_path / "kpkg" / "__pycache__").glob("caller.caller-*.nbi")), "not cached"
    assert _run(tmp_path) == "6.0"  # loaded from the cache
    _package(tmp_path, scale=5.0, offset=0.0)  # only the callee's body changes
    assert _run(tmp_path) == "10.0"
    _package(tmp_path, scale=5.0, offset=1.0)  # only a constant the caller reads changes
    assert _run(tmp_path) == "11.0"
