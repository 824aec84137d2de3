"""Random corruptions of the shipped recipes: load_recipe accepts them or refuses them with one
line (a QuadsynError), never another exception (which the CLI would report as exit 1)."""

import random

import pytest
from helpers import ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadsyn.errors import QuadsynError
from quadsyn.recipe import load_recipe

RECIPES = sorted((ROOT / "recipes").glob("*.yaml"))
TEXTS = {p.name: p.read_text() for p in RECIPES}
# values a user might type anywhere a number, list or name is expected
HOSTILE = ["abc", "-1", "0", "1e308", "-1e308", ".nan", ".inf", "[]", "{}", "[[1, 0], [0]]",
           "[1, 2, 3]", "null", "true", "'..'", "'a/b'", "1e-9", "[1e300, 1e300, 1e300, 1e300]",
           "[[]]", "x" * 300, "!!binary aGVsbG8=", "&a [*a]", "'\x00'", "2.5", "100000000"]


def _corrupt(text: str, rnd: random.Random) -> str:
    lines = text.splitlines()
    kind = rnd.randrange(5)
    i = rnd.randrange(len(lines))
    if kind == 0 and ":" in lines[i]:                 # replace a value
        head = lines[i].split(":", 1)[0]
        lines[i] = f"{head}: {rnd.choice(HOSTILE)}"
    elif kind == 1:                                   # delete a line
        del lines[i]
    elif kind == 2:                                   # duplicate a line (duplicate keys)
        lines.insert(i, lines[i])
    elif kind == 3:                                   # truncate the file
        lines = lines[:i]
    else:                                             # replace one character
        if lines[i]:
            j = rnd.randrange(len(lines[i]))
            lines[i] = lines[i][:j] + rnd.choice("[]{}:,-&*!|>'\"#%@`\t") + lines[i][j + 1:]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("name", sorted(TEXTS))
@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(1, 3))
def test_corrupted_recipes_load_or_fail_with_one_line(tmp_path, name, seed, n):
    rnd = random.Random(seed)
    text = TEXTS[name]
    for _ in range(n):
        text = _corrupt(text, rnd)
    path = (ROOT / "recipes" / name).with_name(f".fuzz-{name}")   # resolve paths like the original
    path.write_text(text)
    try:
        load_recipe(path)
    except QuadsynError as exc:
        msg = str(exc)
        assert "\n" not in msg and len(msg) < 600, msg
    finally:
        path.unlink()
