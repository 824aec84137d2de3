import time

import pytest

from quadsyn.errors import RecipeError
from quadsyn.safe_yaml import MAX_NODES, load_yaml


def _bomb(levels: int) -> str:
    """Nine levels of nine aliases: 9**9 leaves once expanded, 1.5 KB as text."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("text, message", [
    (_bomb(9), rf"expands to more than {MAX_NODES} values"),
    ("name: " + "[" * 5000 + "]" * 5000 + "\n", r"nested"),
    ("name: a\nname: b\n", r"line 2 \(duplicate key 'name'\)"),
    ("a: [1, 2\n", r"not valid YAML at line 2"),
])
def test_hostile_yaml_is_refused_with_one_line(tmp_path, text, message):
    f = tmp_path / "r.yaml"
    f.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(RecipeError, match=message) as exc:
        load_yaml(f, RecipeError)
    assert "\n" not in str(exc.value) and len(str(exc.value)) < 300
    assert time.perf_counter() - t0 < 30          # a hang guard, not a speed claim


def test_small_aliases_still_load(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_text(_bomb(3))                        # 9**3 = 729 leaves
    data = load_yaml(f, RecipeError)
    assert len(data["a2"]) == 9 and data["a2"][0][0] == ["x"] * 9


def test_non_utf8_and_non_files(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_bytes(b"name: \xff\n")
    with pytest.raises(RecipeError, match=r"is not UTF-8 text \(byte 6"):
        load_yaml(f, RecipeError)
    with pytest.raises(RecipeError, match="is a folder"):
        load_yaml(tmp_path, RecipeError)
    with pytest.raises(RecipeError, match="is not a regular file"):
        load_yaml("/dev/null", RecipeError)
    with pytest.raises(RecipeError, match="does not exist"):
        load_yaml(tmp_path / "nope.yaml", RecipeError)
    (tmp_path / "nul.yaml").write_text("name: a\x00b\n")
    with pytest.raises(RecipeError, match="NUL"):
        load_yaml(tmp_path / "nul.yaml", RecipeError)
