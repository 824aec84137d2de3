"""The certificate block of the report: verdicts derived from margins, failures in red."""

import re

from quadsyn.certificates import certificate, check, check_passed
from quadsyn.report.certificates import certificate_html, certificates_section


def _rows(html):
    return re.findall(r"<tr( class='(\w+)')?>(.*?)</tr>", html)


def test_a_failing_gating_check_is_red_and_fails_the_certificate():
    art = {"type": "demo", "certificate": certificate(
        {"ok": check(0.5), "bad": check(-0.25), "info": check(-1.0, gating=False),
         "tight": check(-1e-12, tolerance=1e-9)}, "demo guarantee")}
    html = certificate_html("c", art)
    assert "c (demo): certificate <span class='failtext'>FAILED</span>" in html
    rows = {re.search(r"<td>(\w+)</td>", r[2]).group(1): r for r in _rows(html)[1:]}
    assert rows["bad"][1] == "fail" and "FAILED" in rows["bad"][2] and "-0.25" in rows["bad"][2]
    assert rows["ok"][1] == "" and "passed" in rows["ok"][2]
    assert rows["info"][1] == "notmet" and "not met" in rows["info"][2]   # amber, not grey
    assert "informative (does not gate)" in rows["info"][2]
    # margin = value + tolerance = 9.99e-10 >= 0: passed; value and tolerance shown beside it
    assert rows["tight"][1] == "" and "<td>1e-09</td>" in rows["tight"][2]
    assert "Guarantee: demo guarantee" in html


def test_passed_is_derived_from_the_margin_not_read_from_the_artifact():
    # a hand-typed block that claims to pass with a negative margin shows as failed
    art = {"type": "legacy", "certificate": {"passed": True, "guarantee": "g",
                                             "checks": {"x": {"passed": True, "margin": -1e-3}}}}
    html = certificate_html("old", art)
    assert "certificate <span class='failtext'>FAILED</span>" in html
    assert "the artifact says passed: True" in html
    assert "The artifact states passed: True; its margins say False." in html
    assert check_passed({"passed": True, "margin": float("nan")}) is False
    assert check_passed({"passed": True, "margin": None}) is True     # no margin recorded


def test_every_artifact_gets_its_block():
    arts = {"a": {"type": "t", "certificate": certificate({"k": check(1.0)}, "ga")},
            "b": {"type": "u"}}
    html = certificates_section(arts)
    assert html.startswith("<h2 id='certificates'>Certificates</h2>")
    assert "passes exactly when the margin is finite and &gt;= 0" in html    # the rule, stated
    assert "a (t): certificate <span class='pass'>passed</span>" in html
    assert "b (u)</h3><p class='warn'>no certificate</p>" in html


def test_a_shared_certificate_is_shown_once():
    cert = certificate({"k": check(1.0)}, "ga")
    html = certificates_section({"a": {"type": "t", "certificate": cert},
                                 "a-variant": {"type": "t", "certificate": dict(cert)}})
    assert html.count("<table class='cert'>") == 1
    assert "a-variant (t)</h3><p class='note'>The same certificate as a above" in html


def test_an_amber_check_makes_it_passed_with_caveats_never_plain_green():
    cert = certificate({"lemma": check(1.0), "sampled_data": check(-0.2, gating=False)}, "g")
    html = certificate_html("k", {"type": "t", "certificate": cert})
    assert ("k (t): certificate <span class='warn'>passed with caveats (sampled_data not "
            "met)</span>") in html
    assert "class='pass'" not in html
