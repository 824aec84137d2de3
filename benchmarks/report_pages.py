"""Size and rendered height of each shipped recipe's validation page, as headless Chromium shows it.

    python benchmarks/report_pages.py [RUNS_DIR]

Reads ``RUNS_DIR/<recipe name>/validate/report.html`` (default ``runs/``, as ``quadsyn run``
writes them), renders each at 1280 px in headless Chromium and prints bytes, content height,
figures and the verdict sentence of each scenario; with the figures measured before issue 12
(commit 20dcead, in ``BEFORE``) the ratio after/before.
"""

import re
import sys
from html import unescape
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from browser import render  # noqa: E402  (tests/browser.py, a test tool)

from quadsyn.recipe import load_recipe  # noqa: E402

RECIPES = ("quickstart", "paper_table2", "paper_table7", "quadcopter_mpc", "terminal_region")
# bytes, content height [px] at 1280 px of validate/report.html at commit 20dcead
BEFORE = {"quickstart": (351965, 2815), "paper_table2": (587749, 3872),
          "paper_table7": (429065, 3238), "quadcopter_mpc": (2236389, 20127),
          "terminal_region": (1115068, 10945)}


def main(runs: Path) -> None:
    print(f"{'recipe':<16}{'bytes':>10}{'before':>10}{'ratio':>7}{'height px':>11}{'before':>8}"
          f"{'ratio':>7}{'figures':>9}  errors")
    verdicts = []
    for name in RECIPES:
        recipe = load_recipe(ROOT / "recipes" / f"{name}.yaml")
        page = runs / recipe.name / "validate" / "report.html"
        if not page.is_file():
            print(f"{name:<16} (no page at {page})")
            continue
        seen = render(page)
        b0, h0 = BEFORE[name]
        print(f"{name:<16}{seen['bytes']:>10}{b0:>10}{seen['bytes'] / b0:>7.2f}"
              f"{seen['height']:>11}{h0:>8}{seen['height'] / h0:>7.2f}"
              f"{seen['decoded']:>5}/{seen['images']:<3}  {seen['errors'] or 'none'}")
        for s in re.findall(r"<p class='verdict'>(.*?)</p>", page.read_text()):
            verdicts.append(f"{name}: {unescape(re.sub(r'<[^>]+>', '', s))}")
    print()
    print("\n".join(verdicts))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "runs")
