"""The reports as a person sees them: headless Chromium loads each page of the quickstart run,
without a script or resource error, every figure decodes, and a screenshot is written."""

import re

import pytest
from browser import chromium, render, screenshot

pytestmark = pytest.mark.skipif(chromium() is None, reason="chromium is not installed")


@pytest.mark.parametrize("stage", ["identify", "validate"])
def test_page_loads_and_every_figure_decodes(quickstart_pages, stage, tmp_path):
    page = quickstart_pages / stage / "report.html"
    src = page.read_text()
    n_img = src.count("<img ")
    assert n_img >= 4
    assert not re.search(r"(src|href)=['\"]https?://", src)      # offline: nothing external
    seen = render(page)
    assert seen["errors"] == []
    assert seen["images"] == n_img and seen["decoded"] == n_img
    assert seen["width"] <= 1280                                  # nothing runs off the page
    shot = screenshot(page, tmp_path / f"{stage}.png", height=1200)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 10_000


def test_a_broken_figure_is_caught(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text("<!doctype html><html><head><meta charset='utf-8'></head><body>"
                    "<img src='data:image/png;base64,AAAA'><img src='missing.png'></body></html>")
    seen = render(page)
    assert seen["images"] == 2 and seen["decoded"] == 0
    assert any("missing.png" in e for e in seen["errors"])
