import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
M100 = SHARED / "m100"
PX4 = SHARED / "px4" / "sample_log_small.ulg"


def run_cli(*args, cwd=None):
    """Run the quadsyn CLI in a subprocess; returns (exit code, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "quadsyn.cli", *map(str, args)],
                       capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


needs_m100 = pytest.mark.skipif(not (M100 / "Test2.mat").is_file(),
                                reason="real M100 logs not found in ../shared/data")
