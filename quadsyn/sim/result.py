"""The traces of one closed-loop run (:func:`quadsyn.sim.closed_loop.simulate`) and their tables.

States, commands and reference on the integration grid; commands, step times and the
controller's diagnostics at its control instants. The metrics of :mod:`quadsyn.evaluate.metrics`
are computed from these (divergence too: a run that diverged has non-finite states).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

POSE = ("x", "y", "z", "psi")


@dataclass
class SimResult:
    """Traces on the integration grid plus per-control-step records.

    ``X``, ``U`` (the command being sent, before any plant delay), ``pose`` (x, y, z, psi of the
    plant) and ``ref`` (the reference pose) are sampled at ``t``; ``control_t``, ``control_u``,
    ``step_time_s`` and ``diagnostics`` at the controller's samples; with a sensor,
    ``control_pose`` is the pose it reported there (what a flight log records).
    """

    t: np.ndarray
    X: np.ndarray
    U: np.ndarray
    ref: np.ndarray
    ref_rate: np.ndarray
    pose: np.ndarray
    state_names: tuple
    input_names: tuple
    control_t: np.ndarray
    control_u: np.ndarray
    step_time_s: np.ndarray
    diagnostics: list = field(default_factory=list)
    control_pose: np.ndarray | None = None   # the pose the controller saw (a sensor's output)

    @property
    def error(self) -> np.ndarray:
        """Pose error reference - actual (x, y, z, psi), shape (N, 4); yaw wrapped to (-pi, pi]."""
        e = self.ref - self.pose
        e[:, 3] = np.angle(np.exp(1j * e[:, 3]))
        return e

    def to_dataframe(self) -> pd.DataFrame:
        """One row per integration step: t, states, commands, reference pose and errors."""
        cols = {"t": self.t}
        cols.update({n: self.X[:, i] for i, n in enumerate(self.state_names)})
        cols.update({n: self.U[:, i] for i, n in enumerate(self.input_names)})
        for i, a in enumerate(POSE):
            if a not in cols:
                cols[a] = self.pose[:, i]
            cols[f"{a}_ref"] = self.ref[:, i]
        err = self.error
        for i, a in enumerate(POSE):
            cols[f"e_{a}"] = err[:, i]
        return pd.DataFrame(cols)

    def diagnostics_frame(self) -> pd.DataFrame:
        """One row per control step: time, step time, and the controller's diagnostics."""
        df = pd.DataFrame(self.diagnostics)
        df.insert(0, "t", self.control_t)
        df.insert(1, "step_time_ms", self.step_time_s * 1e3)
        return df
