"""Chattering of the Lyapunov NMPC: the summed Lyapunov half-space (before) against the per-axis
decrease (after), on the Table 2 Lissajous, with a synthesized ``nmpc.yaml``.

Prints per form and solver the RMSE per axis and the chattering metric of
:func:`quadsyn.evaluate.metrics.chattering` (sign changes of du per second, total variation per
second), and writes a figure of omega_ref and psi over the first 6 s.

Run: python benchmarks/chattering.py runs/paper-table2/synthesize/nmpc.yaml [--png out.png]
"""

from __future__ import annotations

import argparse

import matplotlib
import numpy as np
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from quadsyn.controllers import REGISTRY  # noqa: E402
from quadsyn.evaluate.metrics import chattering  # noqa: E402
from quadsyn.models.velocity import VelocityModel  # noqa: E402
from quadsyn.sim.closed_loop import simulate  # noqa: E402
from quadsyn.sim.references import Lissajous  # noqa: E402

TABLE2 = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("nmpc_yaml")
    ap.add_argument("--png", default="chattering.png")
    ap.add_argument("--duration", type=float, default=30.0)
    args = ap.parse_args()
    art = yaml.safe_load(open(args.nmpc_yaml))
    model = VelocityModel.from_dict(art["model"], args.nmpc_yaml)
    x0 = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
    runs = {}
    for form in ("sum", "per_axis"):
        for solver in ("fast", "ipopt"):
            a = dict(art, solver=solver, lyapunov=dict(art["lyapunov"], form=form))
            r = simulate(model, REGISTRY["lyapunov_nmpc"].build(a), TABLE2, x0, args.duration,
                         0.01)
            runs[form, solver] = r
            rmse = np.sqrt(np.mean(r.error ** 2, axis=0))
            c = chattering(r.control_t, r.control_u, r.input_names)
            print(f"{form:8s} {solver:5s} rmse x y z psi {np.round(rmse, 4).tolist()}  "
                  "sign changes/s " + str({k: round(v, 2) for k, v in
                                          c["sign_changes_per_s"].items()}) +
                  "  TV/s " + str({k: round(v, 2) for k, v in
                                  c["total_variation_per_s"].items()}))
    fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for form, style in (("sum", "C3"), ("per_axis", "C0")):
        r = runs[form, "fast"]
        m = r.control_t <= 6
        ax[0].step(r.control_t[m], r.control_u[m, 3], where="post", color=style,
                   label=f"{form} (before)" if form == "sum" else f"{form} (after)")
        k = r.t <= 6
        ax[1].plot(r.t[k], r.X[k, 3], color=style)
    ax[0].set_ylabel("omega_ref [rad/s]")
    ax[1].set_ylabel("psi [rad] (psi_ref = 0)")
    ax[1].set_xlabel("t [s]")
    ax[0].legend()
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)
    print(f"figure: {args.png}")


if __name__ == "__main__":
    main()
