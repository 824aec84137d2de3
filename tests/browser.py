"""A report as a person sees it: rendered in headless Chromium, measured and photographed.

A test tool (tests/report/test_browser.py, benchmarks/report_pages.py), not part of quadsyn.

:func:`render` loads a page in headless Chromium (``/usr/bin/chromium`` or ``$CHROMIUM``) with a
probe script injected first in ``<head>``: it records script and resource errors and, once the
page has loaded, whether every ``<img>`` decoded (complete, ``naturalWidth > 0``) and the
content height at the given width. :func:`screenshot` writes a PNG of the top of the page (or
all of it). The page itself is never modified; the probe runs on a temporary copy.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

PROBE = """<script>(function(){window.__errors=[];
addEventListener('error',function(e){var t=e.target||{};window.__errors.push(
 e.message||('failed to load '+(t.tagName||'?')+' '+String(t.src||t.href||'').slice(0,60)));},true);
addEventListener('load',function(){var imgs=[].slice.call(document.images);
 var ok=imgs.filter(function(i){return i.complete&&i.naturalWidth>0;}).length;
 var p=document.createElement('pre');p.id='__probe';p.textContent=JSON.stringify({
  images:imgs.length,decoded:ok,errors:window.__errors,
  height:document.documentElement.scrollHeight,width:document.documentElement.scrollWidth});
 document.body.appendChild(p);});})();</script>"""

FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--force-device-scale-factor=1")


def chromium() -> str | None:
    """The Chromium executable, or None when it is not on the machine."""
    exe = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    return exe if Path(exe).is_file() else shutil.which("chromium")


def _run(args: list[str], timeout: float) -> str:
    with tempfile.TemporaryDirectory(prefix="quadsyn-chromium-") as profile:
        proc = subprocess.run([chromium(), *FLAGS, f"--user-data-dir={profile}", *args],
                              capture_output=True, text=True, timeout=timeout)
    return proc.stdout


def render(page: Path, width: int = 1280, timeout: float = 120.0) -> dict:
    """``{"images", "decoded", "errors", "height", "width", "bytes"}`` of ``page`` at ``width``."""
    page = Path(page)
    src = page.read_text()
    with tempfile.TemporaryDirectory(prefix="quadsyn-probe-") as tmp:
        probe = Path(tmp) / page.name
        probe.write_text(src.replace("<head>", "<head>" + PROBE, 1))
        dom = _run(["--virtual-time-budget=30000", f"--window-size={width},900", "--dump-dom",
                    probe.as_uri()], timeout)
    m = re.search(r"<pre id=\"__probe\">(.*?)</pre>", dom, re.S)
    if m is None:
        raise RuntimeError(f"{page}: the page did not finish loading in Chromium")
    out = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    out["bytes"] = page.stat().st_size
    return out


def screenshot(page: Path, png: Path, width: int = 1280, height: int = 1600,
               timeout: float = 120.0) -> Path:
    """A PNG of the top ``height`` px of ``page`` at ``width`` (the whole page with its full
    content height)."""
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    _run([f"--window-size={width},{height}", f"--screenshot={png.resolve()}",
          Path(page).resolve().as_uri()], timeout)
    if not png.is_file():
        raise RuntimeError(f"{page}: Chromium wrote no screenshot")
    return png
