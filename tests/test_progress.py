import io

from quadsyn import progress


def test_silent_by_default_and_plain_lines_off_a_terminal():
    with progress.task("validate", 2) as step:          # no reporter: nothing, no error
        step("a")
    buf = io.StringIO()
    progress.install(progress.Reporter(buf))
    try:
        with progress.task("validate", 2) as step:
            step("s × kin")
            step("s × kin", done=True)
            step("s × dyn")
            step("s × dyn", done=True)
        with progress.compiling("solver"):
            pass
        progress.note("identify: fitting")
    finally:
        progress.install(None)
    lines = buf.getvalue().splitlines()
    assert lines[:3] == ["validate: s × kin (1/2)", "validate: s × dyn (2/2)",
                         "compiling solver (generated C, cached for later runs) ..."]
    assert lines[3].startswith("compiled solver in ") and lines[4] == "identify: fitting"


def test_a_counter_reports_draws_arriving_in_any_order():
    import io
    with progress.counter("sweep", 3) as tick:             # no reporter: nothing, no error
        tick(1, 3)
    buf = io.StringIO()
    progress.install(progress.Reporter(buf))
    try:
        with progress.counter("sweep (local)", 20) as tick:
            for done in range(1, 21):
                tick(done, 20)
    finally:
        progress.install(None)
    lines = buf.getvalue().splitlines()
    assert lines[0].startswith("sweep (local): 2/20 draws, 0 s, about ")
    assert lines[-1] == "sweep (local): 20/20 draws, 0 s"
    assert len(lines) == 10                                  # a line per tenth


def test_a_slow_sweep_prints_while_draws_arrive(monkeypatch):
    # 100 draws, one every 4 s: a line per tenth would wait 40 s; one comes every 10 s
    import io
    clock = [0.0]
    monkeypatch.setattr(progress.time, "perf_counter", lambda: clock[0])
    buf = io.StringIO()
    progress.install(progress.Reporter(buf))
    try:
        with progress.counter("sweep (dask)", 100) as tick:
            for done in range(1, 11):
                clock[0] += 4.0
                tick(done, 100)
    finally:
        progress.install(None)
    lines = buf.getvalue().splitlines()
    assert lines == ["sweep (dask): 3/100 draws, 12 s, about 388 s left",
                     "sweep (dask): 6/100 draws, 24 s, about 376 s left",
                     "sweep (dask): 9/100 draws, 36 s, about 364 s left",
                     "sweep (dask): 10/100 draws, 40 s, about 360 s left"]
