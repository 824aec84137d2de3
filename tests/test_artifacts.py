import json
import os
import stat
import subprocess
import sys

import pytest
import yaml
from helpers import ROOT, run_cli

from quadsyn.artifacts import (
    STAGING,
    STAMP,
    artifact_path,
    check_output,
    remove_stale,
    resolve_artifact_path,
    staged_dir,
)
from quadsyn.errors import OutputError


def _mark(folder, pid, nonce=None):
    """Give ``folder`` the mark quadsyn writes into a folder it makes beside an output."""
    (folder / STAGING).write_text(json.dumps({"tool": "quadsyn", "pid": int(pid),
                                              "nonce": nonce or folder.name}))

QUICKSTART = ROOT / "recipes" / "quickstart.yaml"


@pytest.mark.parametrize("command", ["identify", "synthesize", "validate", "run"])
def test_a_user_file_in_out_survives_every_command(tmp_path, command):
    keep = tmp_path / "keep"
    keep.mkdir()
    (keep / "notes.txt").write_text("mine")
    code, _, err = run_cli(command, QUICKSTART, "--out", keep)
    assert code == 2
    assert "holds files quadsyn did not write (e.g. 'notes.txt')" in err
    assert len(err.strip().splitlines()) == 1
    assert (keep / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep"]     # no staging left


@pytest.mark.parametrize("command", ["identify", "synthesize", "validate", "run"])
def test_out_that_is_a_file_or_under_a_file_is_refused(tmp_path, command):
    f = tmp_path / "f"
    f.write_text("mine")
    for out in (f, f / "sub"):
        code, _, err = run_cli(command, QUICKSTART, "--out", out)
        assert code == 2, err
        assert "is not a folder" in err
        assert f.read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f"]


def test_out_dot_is_refused_when_the_folder_holds_anything(tmp_path):
    (tmp_path / "x.txt").write_text("mine")
    code, _, err = run_cli("synthesize", QUICKSTART, "--out", ".", cwd=tmp_path)
    assert code == 2 and "x.txt" in err


def test_a_quadsyn_folder_is_replaced_and_stamped(tmp_path):
    out = tmp_path / "stage"
    for text in ("one", "two"):
        with staged_dir(out) as tmp:
            (tmp / "a.txt").write_text(text)
            (tmp / "sub").mkdir()
            (tmp / "sub" / "b.txt").write_text(text)
    assert (out / "a.txt").read_text() == "two"
    assert json.loads((out / STAMP).read_text())["files"] == ["a.txt", "sub/b.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stage"]
    (out / "user.txt").write_text("mine")            # a user adds a file: no longer replaced
    with pytest.raises(OutputError, match="user.txt"):
        check_output(out)


def test_a_failing_stage_leaves_nothing(tmp_path):
    out = tmp_path / "stage"
    with pytest.raises(RuntimeError):
        with staged_dir(out) as tmp:
            (tmp / "a.txt").write_text("half")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_staging_left_by_a_killed_run_is_removed_at_the_next_start(tmp_path):
    dead = _dead_pid()
    stale = tmp_path / ".validate.abc123"
    stale.mkdir()
    _mark(stale, dead)
    (stale / "trace.csv").write_text("")
    live = tmp_path / ".validate.live00"                 # a concurrent writer: kept
    live.mkdir()
    _mark(live, os.getpid())
    foreign = tmp_path / ".validate.user"                # not quadsyn's: kept
    foreign.mkdir()
    with staged_dir(tmp_path / "validate") as tmp:
        (tmp / "m.json").write_text("{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".validate.live00", ".validate.user",
                                                         "validate"]


@pytest.mark.parametrize("make", ["no mark", "bare pid (earlier layout)", "copied mark",
                                  "not quadsyn", "pid is text", "stamped old folder",
                                  "replaced folder with a user's file"])
def test_only_a_folder_quadsyn_marked_as_its_own_is_removed(tmp_path, make):
    """A folder beside an output is removed only with quadsyn's mark naming the folder itself
    and a dead writer -- never for its name (.validate.old, .validate.<anything>)."""
    dead = _dead_pid()
    folder = tmp_path / (".validate.old" if make in ("no mark", "stamped old folder")
                         else ".validate.x1y2z3")
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    if make == "bare pid (earlier layout)":
        (folder / STAGING).write_text(dead)
    elif make == "copied mark":
        _mark(folder, dead, nonce=".validate.other")
    elif make == "not quadsyn":
        (folder / STAGING).write_text(json.dumps({"tool": "x", "pid": int(dead),
                                                  "nonce": folder.name}))
    elif make == "pid is text":
        (folder / STAGING).write_text(json.dumps({"tool": "quadsyn", "pid": dead,
                                                  "nonce": folder.name}))
    elif make == "stamped old folder":
        (folder / STAMP).write_text(json.dumps({"tool": "quadsyn", "files": []}))
    elif make == "replaced folder with a user's file":
        _mark(folder, dead)
        (folder / "notes.txt").unlink()
        (folder / "validate").mkdir()
        (folder / "validate" / "notes.txt").write_text("mine")
    genuine = tmp_path / ".validate.g3nu1n"               # what quadsyn itself leaves
    genuine.mkdir()
    _mark(genuine, dead)
    (genuine / "trace.csv").write_text("")
    assert remove_stale(tmp_path, "validate") == [genuine]
    for _ in range(2):                                    # a stage written, then replaced
        with staged_dir(tmp_path / "validate") as tmp:
            (tmp / "m.json").write_text("{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([folder.name, "validate"])
    assert [p.read_text() for p in folder.rglob("notes.txt")] == ["mine"]


def test_folders_get_the_users_umask(tmp_path):
    old = os.umask(0o022)
    try:
        with staged_dir(tmp_path / "stage") as tmp:
            (tmp / "a.txt").write_text("x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "stage").stat().st_mode) == 0o755


def test_artifact_paths_are_relative_to_the_artifacts_folder(tmp_path):
    for stage in ("identify", "synthesize"):
        (tmp_path / "run" / stage).mkdir(parents=True)
    model = tmp_path / "run" / "identify" / "model.yaml"
    model.write_text("kind: velocity\n")
    assert artifact_path(model, tmp_path / "run" / "synthesize") == "../identify/model.yaml"
    assert artifact_path(tmp_path / "logs" / "f.csv", tmp_path / "run" / "identify") == \
        "../../logs/f.csv"
    assert artifact_path(model, tmp_path / "run") == "identify/model.yaml"
    # read back against the folder the artifact is read from; absolute paths (old artifacts) kept
    assert resolve_artifact_path("../identify/model.yaml", tmp_path / "run" / "synthesize") \
        .read_text() == "kind: velocity\n"
    assert resolve_artifact_path(str(model), tmp_path / "elsewhere") == model


def test_artifact_path_through_a_symlinked_folder_names_the_same_file(tmp_path):
    """The OS follows a symlinked folder before it applies '..': the relative path starts from
    the real folder (a lexical one, '../log.csv', would name real/log.csv, which is missing)."""
    (tmp_path / "real" / "deep").mkdir(parents=True)
    (tmp_path / "link").symlink_to(tmp_path / "real" / "deep", target_is_directory=True)
    (tmp_path / "log.csv").write_text("t\n")
    rel = artifact_path(tmp_path / "log.csv", tmp_path / "link")
    assert rel == "../../log.csv"
    assert resolve_artifact_path(rel, tmp_path / "link").read_text() == "t\n"


def _dead_pid() -> str:
    return subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()


def test_a_run_folder_a_kill_left_without_manifest_is_quadsyns(tmp_path):
    root = tmp_path / "run"
    with staged_dir(root / "identify") as tmp:             # finished, then killed
        (tmp / "model.yaml").write_text("kind: velocity\n")
    staging = root / ".synthesize.abc123"                  # killed while writing
    staging.mkdir()
    _mark(staging, _dead_pid())
    (staging / "kin.yaml").write_text("")
    assert check_output(root, root=True) == root
    (root / "identify" / "notes.txt").write_text("mine")  # a user's file in a stage folder
    with pytest.raises(OutputError, match="no manifest.json"):
        check_output(root, root=True)
    (root / "identify" / "notes.txt").unlink()
    (root / "notes.txt").write_text("mine")               # or beside the stage folders
    with pytest.raises(OutputError, match="no manifest.json"):
        check_output(root, root=True)
    (root / "notes.txt").unlink()
    (root / ".hidden").mkdir()                            # a folder quadsyn did not stamp
    with pytest.raises(OutputError, match="no manifest.json"):
        check_output(root, root=True)


KILLED_RECIPE = """name: killed
identify:
  logs: [{log}]
  holdout: 0.25
synthesize:
  controllers:
    - {{name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}}
"""


def test_run_resumes_in_a_folder_a_kill_left_before_the_manifest(tmp_path):
    recipe = tmp_path / "r.yaml"
    recipe.write_text(KILLED_RECIPE.format(log=ROOT / "data" / "quickstart_flight.csv"))
    clean, out = tmp_path / "clean", tmp_path / "out"
    code, _, err = run_cli("run", recipe, "--out", clean)
    assert code == 0, err
    # the state of a run killed while staging synthesize, before its first manifest write
    # (as quadsyn before this check wrote it: the manifest only after the first stage)
    (out / "identify").mkdir(parents=True)
    for p in (clean / "identify").iterdir():
        (out / "identify" / p.name).write_bytes(p.read_bytes())
    staging = out / ".synthesize.k1ll3d"
    staging.mkdir()
    _mark(staging, _dead_pid())
    (staging / "kin.yaml").write_text("")
    code, stdout, err = run_cli("run", recipe, "--out", out)
    assert code == 0, err
    assert stdout.count("wrote") == 2                     # no manifest: every stage reruns
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    assert files == sorted(str(p.relative_to(clean)) for p in clean.rglob("*"))
    assert (out / "identify" / "model.yaml").read_text() == \
        (clean / "identify" / "model.yaml").read_text()
    kin = [yaml.safe_load((d / "synthesize" / "kin.yaml").read_text()) for d in (clean, out)]
    assert kin[0]["model_source"]["path"] == "../identify/model.yaml"
    assert kin[0] == kin[1]


def test_run_writes_its_manifest_before_the_first_stage(tmp_path):
    log = tmp_path / "bad.csv"                 # identify refuses the log: exit 2
    log.write_text("t,x\n0,1\n0.1,2\n")
    recipe = tmp_path / "r.yaml"
    recipe.write_text(KILLED_RECIPE.format(log=log))
    code, _, err = run_cli("run", recipe, "--out", tmp_path / "out")
    assert code == 2, err
    assert json.loads((tmp_path / "out" / "manifest.json").read_text()) == {
        "quadsyn_run": 1, "stages": {}}
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["manifest.json"]


@pytest.mark.parametrize("name", [".synthesize.old", ".identify.old", ".synthesize.a1b2c3"])
def test_run_force_keeps_a_users_folder_beside_the_stages(tmp_path, name):
    """`run --force` deleted the user's out/.synthesize.old/ (issue 20): a name quadsyn might
    use is not proof that quadsyn made the folder."""
    recipe = tmp_path / "r.yaml"
    recipe.write_text(KILLED_RECIPE.format(log=ROOT / "data" / "quickstart_flight.csv"))
    out = tmp_path / "out"
    code, _, err = run_cli("run", recipe, "--out", out)
    assert code == 0, err
    (out / name).mkdir()
    (out / name / "notes.txt").write_text("mine")
    if not name.endswith(".old"):           # a bare pid, as an earlier quadsyn marked staging
        (out / name / STAGING).write_text(_dead_pid())
    code, stdout, err = run_cli("run", recipe, "--out", out, "--force")
    assert code == 0, err
    assert stdout.count("wrote") == 2
    assert (out / name / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["identify", "manifest.json", "synthesize", name])


def test_a_kill_between_the_renames_is_cleaned_at_the_next_start(tmp_path, monkeypatch):
    out = tmp_path / "stage"
    with staged_dir(out) as tmp:
        (tmp / "a.txt").write_text("one")
    real = type(out).rename

    def killed(self, target):                 # interrupted after out -> .stage.XXXX/stage
        if type(out)(target) == out:
            raise KeyboardInterrupt
        return real(self, target)
    monkeypatch.setattr(type(out), "rename", killed)
    with pytest.raises(KeyboardInterrupt):
        with staged_dir(out) as tmp:
            (tmp / "a.txt").write_text("two")
    monkeypatch.undo()
    left = sorted(p.name for p in tmp_path.iterdir())     # no stage/ for the moment
    assert len(left) == 2 and all(n.startswith(".stage.") for n in left), left
    trash = [tmp_path / n for n in left if (tmp_path / n / "stage").is_dir()]
    assert len(trash) == 1 and (trash[0] / "stage" / "a.txt").read_text() == "one"
    for n in left:                                        # both marked as this writer's
        mark = json.loads((tmp_path / n / STAGING).read_text())
        assert mark == {"tool": "quadsyn", "pid": os.getpid(), "nonce": n}
        _mark(tmp_path / n, _dead_pid())                  # the killed process is gone
    with staged_dir(out) as tmp:
        (tmp / "a.txt").write_text("three")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stage"]
    assert sorted(p.name for p in out.iterdir()) == [STAMP, "a.txt"]


def test_a_stage_folder_killed_before_dropping_its_mark_is_replaced(tmp_path):
    out = tmp_path / "stage"
    with staged_dir(out) as tmp:
        (tmp / "a.txt").write_text("one")
    (out / STAGING).write_text(_dead_pid())   # killed between the rename and the unlink
    assert check_output(out) == out
    with staged_dir(out) as tmp:
        (tmp / "a.txt").write_text("two")
    assert sorted(p.name for p in out.iterdir()) == [STAMP, "a.txt"]
    assert json.loads((out / STAMP).read_text())["files"] == ["a.txt"]


# -- a run folder is quadsyn's only when its manifest.json carries quadsyn's marker -------------
SHA = "0" * 64
FOREIGN_MANIFESTS = {
    "text": "my notes\n", "empty": "", "empty object": "{}", "list": "[1, 2]",
    "stages only": '{"stages": {}}', "format key": '{"format": 1, "stages": {}}',
    "marker not a version": '{"quadsyn_run": "yes", "stages": {}}',
    "marker zero": '{"quadsyn_run": 0, "stages": {}}',
    "earlier layout, no stage folder": json.dumps({"identify": {"inputs": SHA, "outputs": {}}}),
    "earlier layout, extra key": json.dumps({"identify": {"inputs": SHA, "outputs": {}}, "x": 1}),
    "foreign json": '{"name": "flight 3", "identify": "done"}',
}


@pytest.mark.parametrize("name", sorted(FOREIGN_MANIFESTS))
def test_a_manifest_quadsyn_did_not_write_does_not_make_a_run_folder(tmp_path, name):
    root = tmp_path / "run"
    root.mkdir()
    (root / "manifest.json").write_text(FOREIGN_MANIFESTS[name])
    with pytest.raises(OutputError, match=r"run/manifest\.json: .*(not a quadsyn run manifest|"
                       r"quadsyn_run should be).*choose another --out"):
        check_output(root, root=True)
    assert (root / "manifest.json").read_text() == FOREIGN_MANIFESTS[name]


def test_run_refuses_a_folder_with_a_foreign_manifest_and_leaves_it(tmp_path):
    recipe = tmp_path / "r.yaml"
    recipe.write_text(KILLED_RECIPE.format(log=ROOT / "data" / "quickstart_flight.csv"))
    out = tmp_path / "out"
    out.mkdir()
    mine = '{"experiment": "hover", "identify": {"note": "mine"}}\n'
    (out / "manifest.json").write_text(mine)
    for extra in ([], ["--force"]):
        code, _, err = run_cli("run", recipe, "--out", out, *extra)
        assert code == 2, err
        assert len(err.strip().splitlines()) == 1
        assert "manifest.json: is not a quadsyn run manifest (no 'quadsyn_run' key)" in err
        assert (out / "manifest.json").read_text() == mine
        assert sorted(p.name for p in out.iterdir()) == ["manifest.json"]


def test_a_manifest_of_a_newer_quadsyn_is_refused(tmp_path):
    (tmp_path / "manifest.json").write_text('{"quadsyn_run": 2, "stages": {}}')
    (tmp_path / "x").write_text("")
    with pytest.raises(OutputError, match=r"quadsyn_run is 2 but this quadsyn writes run "
                                          r"folders of format 1"):
        check_output(tmp_path, root=True)


def test_the_earlier_manifest_layout_is_read_where_it_is_recognisable(tmp_path):
    """An earlier quadsyn's manifest (no marker) whose every stage is a folder quadsyn
    stamped is read, and written back in the new layout at the next record."""
    from quadsyn.stages.run import Manifest
    root = tmp_path / "run"
    with staged_dir(root / "identify") as tmp:
        (tmp / "model.yaml").write_text("kind: velocity\n")
    old = {"identify": {"inputs": SHA, "outputs": {"model.yaml": SHA}}}
    (root / "manifest.json").write_text(json.dumps(old))
    assert check_output(root, root=True) == root
    m = Manifest(root / "manifest.json")
    assert m.data == old
    m.record("identify", SHA, root / "identify")
    doc = json.loads((root / "manifest.json").read_text())
    assert doc["quadsyn_run"] == 1 and set(doc["stages"]) == {"identify"}
    assert sorted(p.name for p in root.iterdir()) == ["identify", "manifest.json"]


# -- one writer per folder ---------------------------------------------------------------------
HOLD = ("import sys\nfrom quadsyn.artifacts import writer_lock\n"
        "with writer_lock(sys.argv[1]):\n    print('locked', flush=True)\n    sys.stdin.read()\n")


class Holder:
    """Another process holding the writer lock of ``folder`` until it is released."""

    def __init__(self, folder):
        self.p = subprocess.Popen([sys.executable, "-c", HOLD, str(folder)], text=True,
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        assert self.p.stdout.readline().strip() == "locked"
        self.pid = self.p.pid

    def release(self):
        self.p.stdin.close()
        self.p.wait(30)


CTRL = ROOT / "tests" / "hostile" / "corpus" / "_shared" / "ctrl" / "kin.yaml"


@pytest.mark.parametrize("command", ["run", "run-force", "identify", "synthesize", "validate",
                                     "validate-default", "export"])
def test_a_second_writer_is_refused_naming_the_first(tmp_path, command):
    """`validate` during `run --force` on one run folder (issue 20, item 10): the second writer
    exits 2 at once, naming the first one's pid, and writes nothing."""
    recipe = tmp_path / "r.yaml"
    recipe.write_text(KILLED_RECIPE.format(log=ROOT / "data" / "quickstart_flight.csv")
                      .replace("name: killed", "name: q"))
    root = tmp_path / ("runs/q" if command == "validate-default" else "out")
    root.mkdir(parents=True)
    args = {"run": ["run", recipe, "--out", root],
            "run-force": ["run", recipe, "--out", root, "--force"],
            "identify": ["identify", recipe, "--out", root / "identify"],
            "synthesize": ["synthesize", recipe, "--out", root / "synthesize"],
            "validate": ["validate", QUICKSTART, "--out", root / "validate"],
            "validate-default": ["validate", recipe],
            "export": ["export", CTRL, "--out", root / "c"]}[command]
    holder = Holder(root)
    try:
        before = sorted(tmp_path.rglob("*"))
        code, _, err = run_cli(*args, cwd=tmp_path)
        assert code == 2, err
        shown = root.relative_to(tmp_path) if command == "validate-default" else root
        assert err.strip() == (f"error: {shown}: is being written by quadsyn (pid {holder.pid}); "
                               "wait for it or choose another --out")
        assert sorted(tmp_path.rglob("*")) == before
    finally:
        holder.release()


TRY = ("import sys\nfrom quadsyn.artifacts import writer_lock\nfrom quadsyn.errors import "
       "OutputError\ntry:\n    with writer_lock(sys.argv[1]):\n        print('ok')\n"
       "except OutputError as e:\n    print(e)\n")


def test_the_lock_is_reentrant_in_a_process_and_gone_with_its_holder(tmp_path):
    from quadsyn.artifacts import writer_lock

    def other():
        return subprocess.run([sys.executable, "-c", TRY, str(tmp_path)], capture_output=True,
                              text=True).stdout.strip()
    with writer_lock(tmp_path), writer_lock(tmp_path / "stage"):   # run, then its stage
        assert other() == (f"{tmp_path}: is being written by quadsyn (pid {os.getpid()}); "
                           "wait for it or choose another --out")
    assert other() == "ok"                                       # released
    holder = Holder(tmp_path)
    with pytest.raises(OutputError, match=rf"is being written by quadsyn \(pid {holder.pid}\)"):
        with writer_lock(tmp_path):
            pass
    holder.p.kill()                                              # killed: the kernel drops it
    holder.p.wait(30)
    with writer_lock(tmp_path):
        pass
    assert list(tmp_path.iterdir()) == []                        # no lock file, ever
