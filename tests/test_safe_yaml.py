import time
from pathlib import Path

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


# ---------------------------------------------------------------- YAML as people write it

@pytest.mark.parametrize("text, want", [
    ("base: &b {a: 1, b: 2}\nx:\n  <<: *b\n  b: 3\n",              # explicit keys override
     {"base": {"a": 1, "b": 2}, "x": {"a": 1, "b": 3}}),
    ("a: &a {k: 1, p: 1}\nb: &b {k: 2, q: 2}\nx:\n  <<: [*a, *b]\n  z: 0\n",   # earlier wins
     {"a": {"k": 1, "p": 1}, "b": {"k": 2, "q": 2}, "x": {"k": 1, "p": 1, "q": 2, "z": 0}}),
    ("a: &a {k: 1}\nb: &b {<<: *a, j: 2}\nx: {<<: *b, k: 3}\n",     # merges of merges
     {"a": {"k": 1}, "b": {"k": 1, "j": 2}, "x": {"k": 3, "j": 2}}),
    ("a: &a {k: 1, j: 2}\nx:\n  <<: *a\n  k: 5\ny: *a\n",           # the base itself unchanged
     {"a": {"k": 1, "j": 2}, "x": {"k": 5, "j": 2}, "y": {"k": 1, "j": 2}}),
    ("x: {<<: {k: 1}, j: 2}\n", {"x": {"k": 1, "j": 2}}),            # an inline mapping
    ("x: {'<<': 1}\n", {"x": {"<<": 1}}),                             # quoted: a plain key
])
def test_merge_keys_load(tmp_path, text, want):
    f = tmp_path / "r.yaml"
    f.write_text(text)
    assert load_yaml(f, RecipeError) == want


def _merge_bomb(levels: int) -> str:
    lines = ["a0: &a0 {" + ", ".join(f"k{i}: {i}" for i in range(9)) + "}"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} {{<<: [" + ", ".join([f"*a{i - 1}"] * 9) + "]}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("text, message", [
    ("a: &a {k: 1}\nx:\n  <<: *a\n  z: 0\n  z: 1\n", r"line 5 \(duplicate key 'z'\)"),
    ("a: &a {k: 1}\nx:\n  <<: *a\n  <<: *a\n", r"line 4 \(duplicate key '<<'\)"),
    ("a: &a {k: 1, k: 2}\nx: {<<: *a}\n", r"duplicate key 'k'"),
    ("a: &a 1\nx: {<<: *a}\n", r"not valid YAML .*mapping or list of mappings for merging"),
    (_merge_bomb(10), rf"line 6: expands to more than {MAX_NODES} values"),
])
def test_merge_keys_keep_the_guards(tmp_path, text, message):
    f = tmp_path / "r.yaml"
    f.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(RecipeError, match=message):
        load_yaml(f, RecipeError)
    assert time.perf_counter() - t0 < 30


@pytest.mark.parametrize("value, message", [
    ("1:30", "1:30 is read by YAML 1.1 as the base-60 number 90; write 90 or quote it"),
    ("-1:00:00", "-1:00:00 is read by YAML 1.1 as the base-60 number -3600; write -3600 or "
                 "quote it"),
    ("1:30.5", "1:30.5 is read by YAML 1.1 as the base-60 number 90.5; write 90.5 or quote it"),
    ("010", "010 is read by YAML 1.1 as the octal number 8; write 8, or 10 without the "
            "leading zero, or quote it"),
    ("-017", "-017 is read by YAML 1.1 as the octal number -15; write -15, or -17 without the "
             "leading zero, or quote it"),
    ("00", "00 is read by YAML 1.1 as the octal number 0; write 0 or quote it"),
])
def test_yaml11_number_forms_are_refused_saying_how_they_were_read(tmp_path, value, message):
    f = tmp_path / "r.yaml"
    for text, line in ((f"name: c\nduration_s: {value}\n", 2), (f"gains: [1, {value}]\n", 1),
                       (f"{{{value}: x}}\n", 1)):              # a value, in a list, a key
        f.write_text(text)
        with pytest.raises(RecipeError) as exc:
            load_yaml(f, RecipeError)
        assert str(exc.value) == f"{f}: line {line}: {message}"


def test_numbers_as_people_mean_them_still_load(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_text("v: [0, -0, +0, 0.5, 10, 1_000, 0x1f, 0b11, 1e-9, 1.5e3, .inf, 010.5, "
                 "'1:30', '010', 0:30, 08, 0o10, 12:60]\n")
    assert load_yaml(f, RecipeError)["v"] == [
        0, 0, 0, 0.5, 10, 1000, 31, 3, 1e-9, 1500.0, float("inf"), 10.5,
        "1:30", "010", "0:30", "08", "0o10", "12:60"]     # the last four: strings, as in PyYAML


def test_a_recipe_with_merge_keys_loads(tmp_path):
    from quadsyn.recipe import load_recipe
    (tmp_path / "model.yaml").write_text((Path(__file__).parent / "hostile" / "corpus" /
                                          "_shared" / "model.yaml").read_text())
    (tmp_path / "r.yaml").write_text("""name: merged
model: model.yaml
synthesize:
  controllers:
    - &kin {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {<<: *kin, name: kin_fast, K2: [4, 4, 4, 10]}
validate:
  scenarios:
    - &hover
      name: hover
      duration_s: 1
      reference: {type: setpoint, position: [0, 0, 1], yaw: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      controllers: [kin, kin_fast]
    - <<: *hover
      name: climb
      reference: {type: setpoint, position: [0, 0, 2], yaw: 0}
""")
    r = load_recipe(tmp_path / "r.yaml")
    assert [c.name for c in r.controllers] == ["kin", "kin_fast"]
    assert list(r.controller("kin_fast").spec.K2) == [4, 4, 4, 10]
    assert list(r.controller("kin_fast").spec.K1) == [1, 1, 1, 1]
    assert [s.name for s in r.validate.scenarios] == ["hover", "climb"]
    assert r.validate.scenarios[1].duration_s == 1
    assert r.validate.scenarios[1].controllers == ("kin", "kin_fast")
