"""The committed hostile corpus (tests/hostile/corpus/, issue 14) replayed through the CLI.

Every case of cases.yaml runs in-process through the Typer app in a scratch copy of its folder:
its exit code is the manifest's (never 1), a refusal prints exactly one stderr line that matches
the manifest's regex, is at most ``MAX_LINE`` characters and quotes no word (a path, a value)
over ``MAX_WORD``, and writes nothing (the scratch tree is the same before and after); a user's
file survives every command. A handful run again as ``python -m quadsyn.cli`` subprocesses
under a timeout, so a hang fails the test.
"""

import sys
from pathlib import Path

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))
from replay import CORPUS, Outcome, load_cases, problems, replay, verdict  # noqa: E402

CASES = load_cases()
BY_ID = {c["id"]: c for c in CASES}
# the cases whose former failure was a hang, a FIFO, a memory blow-up or a user's file lost,
# once more in a real process with a deadline
SUBPROCESS = ("recipe-alias-bomb-run", "recipe-deep-lists", "log-is-fifo",
              "controller-period-1e-9", "out-user-file-run", "manifest-foreign-npm",
              "second-writer-validate-default")
COMMANDS = {"identify", "synthesize", "validate", "run", "check", "export", "report", "inspect"}
FAMILIES = {"recipe", "csv", "mat", "ulog", "model yaml", "controller yaml", "file kinds",
            "cli/out"}


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_case_in_process(case, tmp_path):
    o = replay(case, tmp_path, timeout=120)
    assert not problems(case, o), (problems(case, o), o.stderr[-600:])


@pytest.mark.parametrize("case_id", SUBPROCESS)
def test_case_in_subprocess(case_id, tmp_path):
    case = BY_ID[case_id]
    o = replay(case, tmp_path, timeout=60, subprocess_run=True)
    assert not problems(case, o), (problems(case, o), o.stderr[-600:])


def test_manifest_is_well_formed():
    ids = [c["id"] for c in CASES]
    assert len(ids) == len(set(ids))
    for c in CASES:
        assert c["family"] in FAMILIES, c["id"]
        assert c["command"][0] in COMMANDS, c["id"]
        assert c["exit"] in (0, 2), c["id"]             # 1 is never the right answer
        assert c["exit"] == 0 or c["stderr"], c["id"]    # every refusal states its message
    folders = {p.name for p in CORPUS.iterdir() if p.is_dir() and p.name != "_shared"}
    assert folders <= set(ids), folders - set(ids)      # no orphan case folder
    # every class the issue names is in the corpus
    classes = {c["class"] for c in CASES}
    for cls in ("text decoding", "YAML construction", "field types", "numeric ranges",
                "log encodings", "missing fields", "file kinds", "time units", "plausibility",
                "names and paths", "user file in --out", "--out is a file", "--out under a file",
                "--out '.'", "--out ''", "unwritable --out",
                # issue 20, items 1 and 10
                "foreign manifest.json in run --out", "user file as report --out",
                "user folder named like quadsyn's backup", "second writer on one folder"):
        assert cls in classes, cls


def test_corpus_is_what_the_generator_writes(tmp_path):
    import make_corpus
    make_corpus.main(tmp_path / "corpus")
    mine = {p.relative_to(CORPUS): p.read_bytes() for p in CORPUS.rglob("*") if p.is_file()}
    new = {p.relative_to(tmp_path / "corpus"): p.read_bytes()
           for p in (tmp_path / "corpus").rglob("*") if p.is_file()}
    assert sorted(mine) == sorted(new)
    assert [k for k in mine if mine[k] != new[k]] == []
    assert sum(map(len, mine.values())) < 1_200_000     # 331 cases of KBs, no copied logs


def test_judge_catches_what_it_must(tmp_path):
    """The verdicts the table counts: a valid recipe said to be refused is a silent
    acceptance, and a refusal that wrote something, printed two lines or missed its regex is
    reported."""
    case = dict(BY_ID["recipe-latin1"], id="_valid", exit=2, stderr="never printed")
    shared = Path(CORPUS / "_shared")
    (tmp_path / "r.yaml").write_text(f"name: ok\nmodel: {shared / 'model.yaml'}\nsynthesize:\n"
                                     "  controllers:\n    - {name: kin, type: kinematic, "
                                     "K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}\n")
    from replay import invoke
    code, out, err = invoke(["check", str(tmp_path / "r.yaml")], tmp_path)
    o = Outcome(code, out, err)
    assert code == 0 and verdict(case, o) == "silent acceptance"
    assert problems(case, Outcome(2, "", "error: a\nerror: b\n", ["x"])) == [
        "2 stderr lines instead of one", "wrote ['x']", "stderr does not match 'never printed'"]
    assert problems(case, Outcome(2, "", "error: " + "x" * 400)) == [
        "stderr line of 407 characters", "a word of 400 characters quoted",
        "stderr does not match 'never printed'"]
    assert problems(case, Outcome(2, "", "error: " + "x " * 50 + "y" * 121)) == [
        "a word of 121 characters quoted", "stderr does not match 'never printed'"]
    assert problems(case, Outcome(None)) == ["hang"]
    assert verdict(case, Outcome(1)) == "exit 1"


def test_cases_yaml_loads_with_the_projects_loader():
    from quadsyn.errors import QuadsynError
    from quadsyn.safe_yaml import load_yaml
    assert load_yaml(CORPUS / "cases.yaml", QuadsynError) == yaml.safe_load(
        (CORPUS / "cases.yaml").read_text())
