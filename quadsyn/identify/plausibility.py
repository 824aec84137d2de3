"""Physical plausibility of an identified velocity model for the vehicle class: a velocity loop.

For the decoupled model M mu_dot + C mu = mu_ref (eq. 20 at omega = 0, where the coupling terms
vanish) axis j settles at mu_j = mu_ref_j / C_j: its static gain from command to velocity is
1 / C_j, its time constant M_j / C_j. A multirotor's velocity loop is built to hold the velocity
it is commanded (gain 1), so a gain far from 1 is the signature of a unit mistake in the commands
or the velocities (x10, km/h, deg/s), which scales 1/C and leaves M/C unchanged. Measured on the
real logs of ../shared/data (M100 Test1-4 and its closed-loop flight, hexacopter Prueba9 and
Prueba1, one log at a time) and on the authors' chi (chi_values.mat):

- static gain 1/C_j: 0.79-1.58 (chi: 0.97-1.58); STATIC_GAIN is a factor 2 either side of 1,
  58 % below the lowest and 27 % above the highest clean value; every unit mistake by x3 or
  more (km/h, x10, x100, deg/s) leaves it.
- time constant M_j/C_j: 0.016-1.07 s (the hexacopter's forward axis the slowest; Test4's z the
  fastest, where the fit puts the lag into a 0.36 s delay). A velocity loop slower than
  TIME_CONSTANT_MAX_S (4.7x the slowest clean one) is no velocity loop the paper's controllers
  are designed for.
- lag (delay + time constant): at least 0.078 s; below LAG_MIN_S (one sample of a 30 Hz log) the
  "velocity" follows the command within a sample: it is most likely the command itself.

Each finding is a :class:`~quadsyn.logs.flightlog.DataWarning` (the model is still written: the
warning names what to check).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..logs.flightlog import DataWarning, unit_guess
from ..models.velocity import AXES

STATIC_GAIN = (0.5, 2.0)      # 1/C_j of a velocity loop (it holds its commanded velocity: 1)
TIME_CONSTANT_MAX_S = 5.0     # M_j/C_j
LAG_MIN_S = 0.03              # delay_j + M_j/C_j


def plausibility_warnings(model, what: str) -> list[str]:
    """The messages for every axis of ``model`` outside the stated ranges; each is also
    issued as a DataWarning. ``what`` names the logs the model was identified from."""
    M, C = np.asarray(model.M_diagonal, float), np.asarray(model.C_diagonal, float)
    delay = np.asarray(model.delay_s, float)
    out = []
    for j, axis in enumerate(AXES):
        yaw = j == 3
        vel, cmd = ("the yaw rates", "the yaw-rate commands") if yaw else \
            ("the velocities", "the commands")
        gain = 1.0 / C[j] if C[j] != 0 else np.inf
        lo, hi = STATIC_GAIN
        if not lo <= gain <= hi:
            if gain > hi:
                guess = f"{unit_guess(gain, vel, yaw)} (or {cmd} x{1 / gain:.2g}?)"
            elif gain > 0:
                guess = f"{unit_guess(1 / gain, cmd, yaw)} (or {vel} x{gain:.2g}?)"
            else:
                guess = ("the velocity runs away from its command (C <= 0): check the signs "
                         "and which columns hold commands and velocities")
            out.append(f"{what}: {axis}'s static gain 1/C is {gain:.3g} (expected "
                       f"{lo:g}-{hi:g} for a velocity loop, which holds the velocity it is "
                       f"commanded): {guess}")
            continue
        tau = M[j] / C[j]
        if tau > TIME_CONSTANT_MAX_S:
            out.append(f"{what}: {axis}'s time constant M/C is {tau:.3g} s (expected at most "
                       f"{TIME_CONSTANT_MAX_S:g} s for a velocity loop): is the time column in "
                       f"seconds, and does the log hold {vel} the vehicle flew?")
        elif tau + delay[j] < LAG_MIN_S:
            out.append(f"{what}: {axis} follows its command within {tau + delay[j]:.3g} s "
                       f"(delay + time constant; a velocity loop takes at least {LAG_MIN_S:g} "
                       f"s): do the velocity columns hold the commands?")
    for msg in out:
        warnings.warn(msg, DataWarning, stacklevel=2)
    return out
