import os
import sys
from pathlib import Path

from hypothesis import settings

# tests/helpers.py is shared by the test packages that mirror quadsyn/
sys.path.insert(0, str(Path(__file__).parent))

# The property tests draw the same examples on every run ("ci", the default): a CI run passes
# or fails on the code, not on the draw. QUADSYN_HYPOTHESIS=explore draws new examples each run
# (how the pyulog re-reading loop of tests/hostile/test_reader_fuzz.py was found); a failure
# found so is then pinned as a test of its own.
settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("QUADSYN_HYPOTHESIS", "ci"))
