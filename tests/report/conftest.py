import pytest
from helpers import ROOT, run_cli


@pytest.fixture(scope="session")
def quickstart_pages(tmp_path_factory):
    """The quickstart recipe run once through the CLI (quiet): its run folder."""
    out = tmp_path_factory.mktemp("qs-pages")
    code, stdout, err = run_cli("run", ROOT / "recipes" / "quickstart.yaml", "--out", out,
                                "--quiet")
    assert code == 0, err
    assert err == ""                                  # --quiet: no progress on stderr
    assert stdout.strip().splitlines()[-1] == f"validate: wrote {out / 'validate' / 'report.html'}"
    return out
