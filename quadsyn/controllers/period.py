"""The control periods quadsyn accepts, in one place: a recipe's ``period_s`` / ``Ts``, a
synthesized artifact's period when it is built or exported, a built controller's ``period``."""

PERIOD_RANGE_S = (1e-3, 10.0)     # [s]: a control loop runs at 0.1 Hz to 1 kHz
PERIOD_WHY = "s; a loop runs at 0.1 Hz to 1 kHz"
