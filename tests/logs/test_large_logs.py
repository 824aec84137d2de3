"""Logs too large to read, or not text at all, are refused before they are parsed (issue 20)."""

import os

import pytest
from helpers import run_cli

from quadsyn.errors import LogError
from quadsyn.logs import readers
from quadsyn.logs.readers import read_log
from quadsyn.synthetic import synthetic_flight, to_csv_frame

MAX_LOG_BYTES = 512 * 2 ** 20           # the stated bound (quadsyn.logs.readers)
HEADER = b"t,x,y,z,psi,vx,vy,vz,psi_rate,u_l_ref,u_m_ref,u_n_ref,omega_ref\n"


def _recipe(tmp_path, log):
    (tmp_path / "r.yaml").write_text(f"name: big\nidentify:\n  logs: [{log}]\n")
    return tmp_path / "r.yaml"


def _sparse(path, head: bytes, size: int):
    with open(path, "wb") as fh:
        fh.write(head)
        fh.truncate(size)                           # a hole: no disk used


def test_a_sparse_2gb_csv_is_refused_from_its_size(tmp_path):
    _sparse(tmp_path / "big.csv", HEADER, 2 ** 31)
    code, _, err = run_cli("identify", _recipe(tmp_path, "big.csv"), "--out", tmp_path / "id")
    assert code == 2, err
    assert "big.csv: is 2,048 MB, more than the 512 MB quadsyn reads in one log" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "id").exists()


def test_a_header_then_nul_bytes_is_refused_from_sampled_blocks(tmp_path):
    _sparse(tmp_path / "nul.csv", HEADER, MAX_LOG_BYTES - 1)
    code, _, err = run_cli("identify", _recipe(tmp_path, "nul.csv"), "--out", tmp_path / "id")
    assert code == 2, err
    assert "nul.csv: holds NUL bytes" in err and "not a text CSV file" in err
    assert len(err.strip().splitlines()) == 1


def test_binary_bytes_in_a_csv_are_refused(tmp_path):
    (tmp_path / "bin.csv").write_bytes(HEADER + bytes(range(1, 32)) * 200)
    with pytest.raises(LogError, match=r"bin\.csv: .* are control characters: not a text CSV"):
        read_log(tmp_path / "bin.csv")


@pytest.mark.parametrize("suffix", [".mat", ".ulg"])
def test_a_zero_filled_binary_log_is_refused(tmp_path, suffix):
    _sparse(tmp_path / f"z{suffix}", b"", 50 * 2 ** 20)
    with pytest.raises(LogError, match=r"starts with 4096 NUL bytes: not a (mat|ulog) file"):
        read_log(tmp_path / f"z{suffix}")


def test_a_csv_longer_than_the_row_bound_is_refused_without_reading_the_rest(tmp_path,
                                                                             monkeypatch):
    to_csv_frame(synthetic_flight(duration_s=20, seed=1)).to_csv(tmp_path / "l.csv",
                                                                  index=False)
    read_log(tmp_path / "l.csv")                        # 600 rows: fine
    monkeypatch.setattr(readers, "MAX_LOG_ROWS", 500, raising=False)
    with pytest.raises(LogError, match=r"l\.csv: has more than 500 rows"):
        read_log(tmp_path / "l.csv")


def test_a_valid_log_is_not_touched_by_the_sniffing(tmp_path):
    to_csv_frame(synthetic_flight(duration_s=20, seed=1)).to_csv(tmp_path / "ok.csv",
                                                                  index=False)
    assert os.path.getsize(tmp_path / "ok.csv") > 16 * 4096   # every sampled block is text
    assert read_log(tmp_path / "ok.csv").n == 600
