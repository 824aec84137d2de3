"""Large and garbage logs: the read rate under the bounds, the time to refuse beyond them.

    python benchmarks/large_logs.py

Writes, in a temporary folder, CSV logs of 100 k and 1 M rows (a smooth flight: positions,
their exact world velocities, commands) and times quadsyn.logs.readers.read_log on them (what
identify does with each log before fitting: parse, check, clean) with the peak of the memory
Python and numpy allocate (tracemalloc). Then the time to refuse each file beyond the bounds:
5 M rows (written for real, ~650 MB: above MAX_LOG_BYTES), a 2 GB sparse CSV, a valid header
then NUL bytes up to just under MAX_LOG_BYTES (sparse), binary bytes, a zero-filled .mat and
.ulg, and 1,000,001 short rows (under the size bound, over MAX_LOG_ROWS).
"""

import tempfile
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np

from quadsyn.errors import LogError
from quadsyn.logs.flightlog import MAX_LOG_ROWS, DataWarning
from quadsyn.logs.readers import MAX_LOG_BYTES, read_log

HEADER = "t,x,y,z,psi,vx,vy,vz,psi_rate,u_l_ref,u_m_ref,u_n_ref,omega_ref\n"
RATE_HZ = 100.0


def block(start: int, n: int) -> np.ndarray:
    t = (start + np.arange(n)) / RATE_HZ
    w = np.array([0.3, 0.21, 0.13, 0.05])
    a = np.array([2.0, 1.5, 0.5, 0.8])
    pose = a * np.sin(w * t[:, None])
    vel = a * w * np.cos(w * t[:, None])
    return np.column_stack([t, pose, vel, vel])


def write_csv(path: Path, rows: int, chunk: int = 500_000) -> None:
    with open(path, "w") as fh:
        fh.write(HEADER)
        for s in range(0, rows, chunk):
            np.savetxt(fh, block(s, min(chunk, rows - s)), fmt="%.6g", delimiter=",")


def timed(path: Path):
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataWarning)
            log = read_log(path)
        what = f"read, {log.n:,} samples"
    except LogError as exc:
        what = f"refused: {str(exc).replace(str(path), path.name)[:110]}"
    dt = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return dt, peak, what


def main():
    print(f"MAX_LOG_BYTES {MAX_LOG_BYTES / 2 ** 20:.0f} MB, MAX_LOG_ROWS {MAX_LOG_ROWS:,}\n")
    print("| file | size | time | peak memory | rows/s | outcome |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cases = []
        for rows in (100_000, 1_000_000):
            p = tmp / f"rows_{rows}.csv"
            write_csv(p, rows)
            cases.append((f"{rows:,} rows", p, rows))
        p = tmp / "rows_5000000.csv"
        write_csv(p, 5_000_000)
        cases.append(("5,000,000 rows", p, None))
        p = tmp / "short_rows.csv"                     # under the size bound, over the rows
        with open(p, "w") as fh:
            fh.write(HEADER)
            fh.write("0,0,0,0,0,0,0,0,0,0,0,0,0\n" * (MAX_LOG_ROWS + 1))
        cases.append((f"{MAX_LOG_ROWS + 1:,} short rows", p, None))
        p = tmp / "sparse_2gb.csv"
        with open(p, "wb") as fh:
            fh.write(HEADER.encode())
            fh.truncate(2 ** 31)
        cases.append(("2 GB sparse CSV", p, None))
        p = tmp / "header_then_nul.csv"
        with open(p, "wb") as fh:
            fh.write(HEADER.encode())
            fh.truncate(MAX_LOG_BYTES - 1)
        cases.append(("header, then NUL bytes", p, None))
        p = tmp / "binary.csv"
        p.write_bytes(HEADER.encode() + np.random.default_rng(0).bytes(50 * 2 ** 20))
        cases.append(("header, then 50 MB random bytes", p, None))
        for suffix in (".mat", ".ulg"):
            p = tmp / f"zeros{suffix}"
            with open(p, "wb") as fh:
                fh.truncate(400 * 2 ** 20)
            cases.append((f"400 MB of NUL as {suffix}", p, None))
        for name, path, rows in cases:
            dt, peak, what = timed(path)
            rate = f"{rows / dt:,.0f}" if rows and what.startswith("read") else "-"
            print(f"| {name} | {path.stat().st_size / 2 ** 20:,.0f} MB | {dt:.3f} s | "
                  f"{peak / 2 ** 20:,.0f} MB | {rate} | {what} |", flush=True)
            path.unlink()


if __name__ == "__main__":
    main()
