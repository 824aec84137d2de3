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
