import os
import sys
from pathlib import Path

# numpy's BLAS on one thread, as the quadsyn command runs it (quadsyn.cli._one_blas_thread):
# set before numpy is imported here, and inherited by every CLI subprocess and pool worker.
# On a busy machine threaded OpenBLAS made a law-recovery test 3x slower.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from hypothesis import settings  # noqa: E402

# tests/helpers.py is shared by the test packages that mirror quadsyn/
sys.path.insert(0, str(Path(__file__).parent))

# The property tests draw the same examples on every run ("ci", the default): a CI run passes
# or fails on the code, not on the draw. QUADSYN_HYPOTHESIS=explore draws new examples each run
# (how the pyulog re-reading loop of tests/hostile/test_reader_fuzz.py was found); a failure
# found so is then pinned as a test of its own.
settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("QUADSYN_HYPOTHESIS", "ci"))


def pytest_configure(config):
    """numpy may have been imported by a plugin before this file set the variables: its
    OpenBLAS is then set to one thread through its own entry point."""
    if "numpy" in sys.modules and os.environ.get("OPENBLAS_NUM_THREADS") == "1":
        from quadsyn.sim.blas_threads import _entry_points
        ep = _entry_points()
        if ep is not None:
            ep[0](1)
