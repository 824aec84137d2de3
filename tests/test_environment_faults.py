"""The machine's faults are the user's to fix, and say so: a full disk, a folder that cannot be
renamed, a cache path that is a file, an empty QUADSYN_CACHE, a file name that is not UTF-8, an
integer beyond a float. Each is exit 2 with one line naming the path, the system's reason and
what to do; nothing is left behind (no staging folder, no half-replaced stage folder)."""

import errno
import os
import shutil
import sys
from pathlib import Path

import pytest
import typer
import yaml
from helpers import ROOT

from quadsyn.errors import QuadsynError

SHARED = ROOT / "tests" / "hostile" / "corpus" / "_shared"
RECIPE = (ROOT / "tests" / "hostile" / "corpus" / "controller-missing-K1" / "r.yaml").read_text()


def _no_leftovers(folder: Path, *keep: str) -> None:
    assert sorted(p.name for p in folder.iterdir()) == sorted(keep)


def _enospc(*_a, **_k):
    raise OSError(errno.ENOSPC, "No space left on device", "/full/disk/file")


def test_a_full_disk_while_writing_a_stage_is_one_line_and_leaves_nothing(tmp_path):
    from quadsyn.artifacts import staged_dir
    from quadsyn.errors import EnvironmentFault
    with pytest.raises(EnvironmentFault, match=r"^/full/disk/file: cannot write .*out: No space "
                                               r"left on device \(ENOSPC\); free space on that "
                                               r"disk, or write elsewhere \(--out\)$"):
        with staged_dir(tmp_path / "out") as tmp:
            (tmp / "a.txt").write_text("partial")
            _enospc()
    _no_leftovers(tmp_path)


def test_synthesize_on_a_full_disk_exits_2_naming_the_reason(tmp_path, monkeypatch, capsys):
    import quadsyn.stages.synthesize as synth
    from quadsyn.cli import _guard
    from quadsyn.recipe import load_recipe
    shutil.copy(SHARED / "model.yaml", tmp_path / "model.yaml")
    (tmp_path / "r.yaml").write_text(RECIPE.replace("../_shared/model.yaml", "model.yaml"))
    monkeypatch.setattr(synth, "write_yaml", _enospc)
    with pytest.raises(typer.Exit) as exit_:
        _guard(lambda: synth.run_synthesize(load_recipe(tmp_path / "r.yaml"), None,
                                            tmp_path / "s"), quiet=True)
    assert exit_.value.exit_code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device (ENOSPC)" in err[0], err
    _no_leftovers(tmp_path, "model.yaml", "r.yaml")


@pytest.mark.parametrize("existing", [False, True])
def test_a_stage_folder_that_cannot_be_renamed_is_restored_and_nothing_left(
        tmp_path, monkeypatch, existing):
    from quadsyn.artifacts import staged_dir
    from quadsyn.errors import EnvironmentFault
    out = tmp_path / "validate"
    if existing:
        with staged_dir(out) as tmp:
            (tmp / "metrics.json").write_text("old")
    real = Path.rename

    def refuse(self, target):
        if Path(target) == out and self.name != "validate":   # the new one, not the old put back
            raise PermissionError(errno.EPERM, "Operation not permitted", str(self))
        return real(self, target)
    monkeypatch.setattr(Path, "rename", refuse)
    with pytest.raises(EnvironmentFault, match=r"validate: cannot put the new validate in "
                                               r"place: Operation not permitted \(EPERM\); .*"
                                               r"immutable flag"):
        with staged_dir(out) as tmp:
            (tmp / "metrics.json").write_text("new")
    if existing:
        _no_leftovers(tmp_path, "validate")
        assert (out / "metrics.json").read_text() == "old"
    else:
        _no_leftovers(tmp_path)


def test_a_staging_folder_made_read_only_is_still_removed(tmp_path):
    from quadsyn.artifacts import staged_dir
    with pytest.raises(RuntimeError):
        with staged_dir(tmp_path / "out") as tmp:
            (tmp / "sub").mkdir()
            (tmp / "sub" / "f").write_text("x")
            os.chmod(tmp / "sub", 0o500)
            raise RuntimeError("stage failed")
    _no_leftovers(tmp_path)


def test_an_oserror_escaping_a_stage_is_exit_2_with_one_line(capsys):
    from quadsyn.cli import _guard

    def stage():
        raise OSError(errno.EROFS, "Read-only file system", "runs/x/manifest.tmp")
    with pytest.raises(typer.Exit) as exit_:
        _guard(stage, quiet=True)
    assert exit_.value.exit_code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["error: runs/x/manifest.tmp: cannot read or write it: Read-only file system "
                   "(EROFS); the file system is read-only: write elsewhere (--out)"]


def _tiny_function():
    import casadi as ca
    x = ca.SX.sym("x")
    return ca.Function("qs_cache_probe", [x], [2 * x + 1])


@pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                    reason="no C compiler")
@pytest.mark.parametrize("kind", ["file", "under-a-file"])
def test_a_cache_path_that_is_a_file_says_to_set_quadsyn_cache(tmp_path, monkeypatch, kind):
    from quadsyn.controllers import solver_cache
    from quadsyn.errors import EnvironmentFault
    (tmp_path / "afile").write_text("not a folder")
    cache = tmp_path / "afile" if kind == "file" else tmp_path / "afile" / "sub"
    monkeypatch.setenv("QUADSYN_CACHE", str(cache))
    with pytest.raises(EnvironmentFault, match=r"^QUADSYN_CACHE=.*afile.*: cannot use it as the "
                                               r"compiled-solver cache: Not a directory "
                                               r"\(ENOTDIR\); set QUADSYN_CACHE to a writable "
                                               r"folder"):
        solver_cache.compiled(_tiny_function(), {"probe": kind})


@pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                    reason="no C compiler")
def test_an_unwritable_cache_says_to_set_quadsyn_cache(tmp_path, monkeypatch):
    from quadsyn.controllers import solver_cache
    from quadsyn.errors import EnvironmentFault
    monkeypatch.setenv("QUADSYN_CACHE", str(tmp_path / "cache"))
    real = Path.mkdir

    def refuse(self, *a, **k):
        if self == tmp_path / "cache":
            raise PermissionError(errno.EACCES, "Permission denied", str(self))
        return real(self, *a, **k)
    monkeypatch.setattr(Path, "mkdir", refuse)
    with pytest.raises(EnvironmentFault, match=r"QUADSYN_CACHE=.*cache: cannot use it as the "
                                               r"compiled-solver cache: Permission denied "
                                               r"\(EACCES\)"):
        solver_cache.compiled(_tiny_function(), {"probe": "unwritable"})


def test_an_empty_quadsyn_cache_is_unset_never_the_working_folder(tmp_path, monkeypatch):
    from quadsyn.controllers import solver_cache
    monkeypatch.setenv("QUADSYN_CACHE", "")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.chdir(tmp_path)
    assert solver_cache.cache_dir() == tmp_path / "home" / ".cache" / "quadsyn"
    monkeypatch.setenv("QUADSYN_CACHE", "  ")
    assert solver_cache.cache_dir() == tmp_path / "home" / ".cache" / "quadsyn"


@pytest.mark.skipif(sys.platform == "darwin", reason="macOS refuses non-UTF-8 file names")
def test_a_log_whose_name_is_not_utf8_is_refused_naming_it(tmp_path):
    import subprocess
    name = b"fl\xffght.csv"
    shutil.copy(SHARED / "flight.csv", os.path.join(os.fsencode(tmp_path), name))
    (tmp_path / "r.yaml").write_text("name: ri\nidentify:\n  logs: [x.csv]\n")
    (tmp_path / "x.csv").write_text("t\n")
    p = subprocess.run([sys.executable.encode(), b"-m", b"quadsyn.cli", b"-q", b"identify",
                        b"r.yaml", b"--log", name, b"--out", b"oi"], capture_output=True,
                       cwd=tmp_path)
    err = p.stderr.decode("utf-8", "replace").strip().splitlines()
    assert p.returncode == 2, err
    assert len(err) == 1 and "the file name" in err[0] and r"fl\xffght.csv is not valid UTF-8" \
        in err[0] and "rename the file" in err[0], err
    assert not (tmp_path / "oi").exists()


def test_an_integer_beyond_a_float_in_a_recipe_gain_is_refused_with_its_key(tmp_path):
    from quadsyn.recipe import load_recipe
    doc = yaml.safe_load(RECIPE)
    shutil.copy(SHARED / "model.yaml", tmp_path / "model.yaml")
    doc["model"] = "model.yaml"
    doc["synthesize"]["controllers"][0]["K1"] = [int("7" * 400), 1, 1, 1]
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(QuadsynError, match=r"synthesize\.controllers\[0\]\.K1\[0\] should be a "
                                           r"finite number but is an integer of about 400 "
                                           r"digits"):
        load_recipe(tmp_path / "r.yaml")
