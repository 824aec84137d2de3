"""Certificates: named numerical checks with margins, and the block an artifact carries.

A check's ``margin`` is signed so that the check passes exactly when ``margin >= 0``; ``passed``
is derived from it here and never typed in by a family. Where floating point cannot decide a
condition that holds with equality in exact arithmetic, the check states its numerical
``tolerance`` and the margin includes it (the requirement is ``value >= -tolerance``, so
``margin = value + tolerance``; ``value`` is kept beside it). A check that informs but does not
gate the guarantee is marked ``gating: False``: it is shown, and its failure does not fail the
certificate.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def check(value: float, *, tolerance: float = 0.0, gating: bool = True, **info) -> dict:
    """One named check: ``value >= -tolerance`` is the requirement."""
    value = float(value)
    margin = value + float(tolerance)
    out = {"passed": bool(np.isfinite(margin) and margin >= 0.0), "margin": margin}
    if tolerance:
        out.update(value=value, tolerance=float(tolerance))
    if not gating:
        out["gating"] = False
    out.update(info)
    return out


def certificate(checks: Mapping[str, dict], guarantee: str) -> dict:
    """The artifact's ``certificate`` block: every check, the guarantee, and ``passed``.

    ``passed`` is true when every gating check passed; each check's own ``passed`` must agree
    with its margin (a check built by hand that claims to pass with a negative margin is an
    internal error, not a certificate).
    """
    for name, c in checks.items():
        if "margin" in c and c["margin"] is not None and bool(c["passed"]) != (c["margin"] >= 0):
            raise ValueError(f"certificate check {name!r}: passed={c['passed']} disagrees with "
                             f"margin {c['margin']!r}")
    passed = all(bool(c["passed"]) for c in checks.values() if c.get("gating", True))
    return {"passed": passed, "checks": dict(checks), "guarantee": guarantee}


def failed(cert: Mapping) -> list[str]:
    """Names of the gating checks that failed."""
    return [n for n, c in cert.get("checks", {}).items()
            if c.get("gating", True) and not c["passed"]]


def check_passed(c: Mapping) -> bool:
    """Whether a recorded check passed, derived from its ``margin`` (finite and >= 0) as
    :func:`check` does; only a check that records no margin is taken at its stated ``passed``."""
    margin = c.get("margin")
    if margin is None:
        return bool(c.get("passed"))
    try:
        margin = float(margin)
    except (TypeError, ValueError):
        return False
    return bool(np.isfinite(margin) and margin >= 0.0)


def is_gating(c: Mapping) -> bool:
    """Whether a check gates the guarantee (every check does unless marked ``gating: False``)."""
    return c.get("gating", True) is not False


def disagreements(cert: Mapping, recomputed: Mapping[str, float] | None = None,
                  rtol: float = 1e-9) -> list[str]:
    """What a certificate read back states that its own numbers do not give, one phrase each
    (empty: it is consistent). Each check's ``passed`` must be the one its ``margin`` gives
    (:func:`check_passed`), the certificate's ``passed`` the conjunction of its gating checks,
    and, for the checks in ``recomputed`` (margins the family computed again from the artifact's
    own values), the stored margin must be that one."""
    out = []
    checks = cert.get("checks")
    if not isinstance(checks, Mapping):
        return ["certificate.checks is missing"]
    for name, c in checks.items():
        if not isinstance(c, Mapping):
            out.append(f"certificate.checks.{name} is not a check")
            continue
        if "margin" in c and c.get("margin") is not None and bool(c.get("passed")) != \
                check_passed(c):
            out.append(f"certificate.checks.{name}.passed is {_yes(c.get('passed'))} but its "
                       f"margin {c['margin']!r} gives {_yes(check_passed(c))}")
    for name, margin in (recomputed or {}).items():
        c = checks.get(name)
        if not isinstance(c, Mapping):
            out.append(f"certificate.checks.{name} is missing")
            continue
        stored = c.get("margin")
        tol = float(c.get("tolerance", 0.0) or 0.0)
        ok = isinstance(stored, (int, float)) and not isinstance(stored, bool) and \
            np.isfinite(margin) and abs(stored - (margin + tol)) <= rtol * max(1.0, abs(margin))
        if not ok:
            out.append(f"certificate.checks.{name}.margin is {stored!r} but the artifact's "
                       f"own values give {margin + tol:.6g}")
    gating = [check_passed(c) for c in checks.values() if isinstance(c, Mapping) and is_gating(c)]
    if bool(cert.get("passed")) != all(gating):
        out.append(f"certificate.passed is {_yes(cert.get('passed'))} but its checks give "
                   f"{_yes(all(gating))}")
    return out


def _yes(v) -> str:
    return "true" if bool(v) else "false"
