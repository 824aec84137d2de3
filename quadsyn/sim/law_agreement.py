"""Whether a controller flies the law a logged flight flew (a replay's first check).

A replay is only a prediction of the flight if the controller flown in simulation is the one
that flew. Every velocity-level controller of a ``compare: flown`` scenario is evaluated open
loop on the logged states: at each logged sample t_k it is called with the logged pose and body
velocity y_k = (eta_k, mu_k) and the scenario's reference, in order (so a law with memory, a
backward difference or a delay prediction, sees the sequence it saw in flight), and its command
is compared with the logged command mu_ref_k. The figures are those of the law-recovery rule
(:func:`quadsyn.identify.law_recovery.residual_stats`): the law agrees when, on every axis, the
99th percentile of |command - logged| is at most 5 % of the 99th percentile of |logged|.
"""

from __future__ import annotations

import numpy as np

from ..identify.law_recovery import BODY_AXES, THRESHOLD, residual_stats


def law_agreement(controller, log, reference, threshold: float = THRESHOLD) -> dict | None:
    """The controller's command on the logged states against the logged command.

    Parameters
    ----------
    controller : Controller
        A velocity-level controller (``level == "velocity"``), reset before use.
    log : FlightLog
        The flight, with ``eta``, ``mu`` and the logged command ``mu_ref``.
    reference : Reference
        The scenario's reference (the flight's desired trajectory).
    threshold : float
        The p99 ratio above which an axis disagrees.

    Returns
    -------
    dict or None
        ``residual_stats`` per body axis plus ``agrees`` and ``rule``; None for a controller
        that does not command velocities (its command cannot be set against mu_ref).
    """
    if getattr(controller, "level", None) != "velocity" or log.mu is None:
        return None
    controller.reset()
    y = np.column_stack([log.eta, log.mu])
    u = np.array([np.asarray(controller(float(t), y[k], reference), float)
                  for k, t in enumerate(log.t)])
    controller.reset()
    logged = np.asarray(log.mu_ref, float)
    stats = residual_stats(u - logged, logged, threshold, BODY_AXES)
    return {"axes": stats["axes"], "worst_axis": stats["worst_axis"],
            "worst_p99_ratio": stats["worst_p99_ratio"], "agrees": stats["recovered"],
            "rule": f"p99 |command - logged mu_ref| <= {100 * threshold:g} % of p99 "
                    "|logged mu_ref| on every axis, the controller called on the logged states"}


def disagreement_message(scenario: str, name: str, source: str, agreement: dict) -> str:
    """The one-line warning of a law that is not the flown one."""
    a = agreement["worst_axis"]
    v = agreement["axes"][a]
    return (f"scenario {scenario!r}: controller {name!r} does not fly the law of {source}: on "
            f"the logged states its command differs from the logged one by p99 {v['p99']:.3g} "
            f"on {a} ({100 * v['p99_ratio']:.0f} % of the logged p99 {v['p99_logged']:.3g}); "
            "the replay predicts another controller than the one flown")
