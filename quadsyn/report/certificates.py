"""The certificate block of every synthesized artifact, rendered for the validation report.

An artifact's ``certificate`` holds named checks with signed margins (:mod:`quadsyn.certificates`).
The report shows each check with its margin (and the value and tolerance where the margin
includes one) and a verdict: passed, FAILED (a gating check fails), or passed with caveats (an
informative check is not met, e.g. the sampled-data check of what is actually flown). Whether
a check passed is derived here from its margin, never read from the artifact, so a check
stored as passed with a negative margin shows as failed (and the disagreement is named). A
failing gating check is shown in red; a non-gating check is marked informative.
"""

from __future__ import annotations

import html

from ..certificates import check_passed, is_gating
from .html import fmt, text


def _row(name: str, c: dict) -> str:
    passed, gating = check_passed(c), is_gating(c)
    if gating:
        verdict, role = ("passed" if passed else "FAILED"), "gating"
    else:
        verdict, role = ("passed" if passed else "not met"), "informative (does not gate)"
    stated = c.get("passed")
    if stated is not None and bool(stated) != passed:
        verdict += f" (the artifact says passed: {bool(stated)})"
    # a failed gating check in red, a failed informative one in amber, a met informative grey
    cls = "fail" if gating and not passed else ("notmet" if not passed else
                                                ("info" if not gating else ""))
    cells = [name, fmt(c.get("margin")), fmt(c.get("value")), fmt(c.get("tolerance")),
             verdict, role]
    tds = "".join(f"<td>{v if i in (1, 2, 3) else html.escape(str(v))}</td>"
                  for i, v in enumerate(cells))
    return f"<tr class='{cls}'>{tds}</tr>" if cls else f"<tr>{tds}</tr>"


def certificate_html(name: str, artifact: dict) -> str:
    """One artifact's certificate: verdict, checks with margins, and the guarantee it gives."""
    cert = artifact.get("certificate")
    title = f"{name} ({artifact.get('type', '?')})"
    if not isinstance(cert, dict) or not isinstance(cert.get("checks"), dict):
        return f"<h3>{html.escape(title)}</h3>" + text("no certificate", "warn")
    checks = {k: c for k, c in cert["checks"].items() if isinstance(c, dict)}
    passed = all(check_passed(c) for c in checks.values() if is_gating(c))
    amber = [k for k, c in checks.items() if not is_gating(c) and not check_passed(c)]
    word, cls = (("FAILED", "failtext") if not passed else
                 (f"passed with caveats ({', '.join(amber)} not met)", "warn") if amber else
                 ("passed", "pass"))
    head = (f"<h3>{html.escape(title)}: certificate "
            f"<span class='{cls}'>{html.escape(word)}</span></h3>")
    rows = "".join(_row(k, c) for k, c in checks.items())
    header = "".join(f"<th>{h}</th>" for h in ("check", "margin", "value", "tolerance",
                                               "passed (from the margin)", "role"))
    out = head + f"<table class='cert'><tr>{header}</tr>{rows}</table>"
    if "passed" in cert and bool(cert["passed"]) != passed:
        out += text(f"The artifact states passed: {bool(cert['passed'])}; its margins say "
                    f"{passed}.", "warn")
    if cert.get("guarantee"):
        out += text(f"Guarantee: {cert['guarantee']}")
    return out


def certificates_section(artifacts: dict) -> str:
    """The report's certificate section: every artifact's block, in the order given."""
    rule = text("Each check's status is derived here from its signed margin: it passes exactly "
                "when the margin is finite and >= 0. Where floating point cannot decide a "
                "condition that holds with equality in exact arithmetic, the check states its "
                "numerical tolerance and the margin includes it (value >= -tolerance, margin = "
                "value + tolerance). A failing gating check fails the certificate (red); an "
                "informative check does not gate: amber when it is not met, grey when it is.")
    blocks, seen = [], {}
    for n, a in artifacts.items():
        cert = a.get("certificate")
        key = repr(cert) if isinstance(cert, dict) else None
        if key is not None and key in seen:            # a shared certificate is shown once
            blocks.append(f"<h3>{html.escape(n)} ({html.escape(str(a.get('type', '?')))})</h3>"
                          + text(f"The same certificate as {seen[key]} above (every check and "
                                 "margin equal)."))
            continue
        if key is not None:
            seen[key] = n
        blocks.append(certificate_html(n, a))
    return "<h2 id='certificates'>Certificates</h2>" + rule + "".join(blocks)
