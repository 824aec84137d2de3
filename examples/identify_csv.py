"""Identify the velocity-input model from a CSV flight log and print its parameters.

    python examples/identify_csv.py [LOG.csv] [OUT_DIR]

LOG.csv defaults to the log that ships in data/ (flown by `quadsyn simulate-log` on the
high-fidelity plant). The CSV needs the canonical columns t, x, y, z, psi, the measured
velocity (u_l, u_m, u_n, omega body frame, or vx, vy, vz, psi_rate world frame) and the
commands u_l_ref, u_m_ref, u_n_ref, omega_ref; other names are mapped with columns={...}.
The artifacts (model.yaml, metrics.json, report.html) go to OUT_DIR/identify (default: a
temporary folder).
"""

import sys
import tempfile
from pathlib import Path

import pandas as pd

import quadsyn

ROOT = Path(__file__).resolve().parent.parent
log = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "data" / "quickstart_flight.csv"
out = Path(sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp()) / "identify"

# A DataFrame works as well as a path: handy when the log needs cleaning in pandas first.
frame = pd.read_csv(log)
fit = quadsyn.identify_model(frame, out=out, holdout=0.25, structure="diagonal",
                       delay="auto", refine="output_error")

# The identified parameters of eq. 20 with their Newey-West standard errors.
print(f"model of {log.name}: {fit.model_doc['structure']}, {len(fit.params)} parameters")
print(f"{'parameter':>9}  {'value':>10}  {'stderr':>10}")
for name, value in fit.params.items():
    print(f"{name:>9}  {value:10.4f}  {fit.stderr[name]:10.4f}")

# The per-axis input delays and how well the model predicts the held-out tail (free run).
validation = fit.metrics["validation"]
print(f"{'axis':>9}  {'delay_s':>10}  {'stderr':>10}  {'fit_%':>7}")
for axis, delay in fit.delay_s.items():
    print(f"{axis:>9}  {delay:10.4f}  {fit.stderr_delay_s[axis]:10.4f}  "
          f"{validation['fit_percent'][axis]:7.1f}")
print(f"artifacts: {fit.out}")

# The model is ready to simulate: d/dt (eta, mu) = f(x, u), x = (eta, mu), u = mu_ref.
model = quadsyn.read_model(fit.out)             # the identify folder or its model.yaml
x, u = [0, 0, 1, 0, 0, 0, 0, 0], [0.5, 0, 0, 0]
print("at hover, u_l_ref = 0.5 m/s: d(mu)/dt =", model.f(x, u)[4:].round(4))
