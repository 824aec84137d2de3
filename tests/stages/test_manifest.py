"""manifest.json read back is checked: a quadsyn manifest (its ``quadsyn_run`` marker) whose
records do not parse records nothing (every stage runs again) and a warning names the file and
the key; --force reruns without one. A manifest without the marker is not quadsyn's: refused."""

import json
import warnings

import pytest

from quadsyn.errors import OutputError
from quadsyn.stages.run import Manifest

SHA = "0" * 64


def marked(stages: str) -> str:
    return '{"quadsyn_run": 1, "stages": ' + stages + "}"


@pytest.mark.parametrize("text, match", [
    (marked('{"identify": {"inputs": "x", "outputs": {}}}'),
     r"manifest\.json: stages\.identify\.inputs should be a sha256 \(64 hex digits\) but is "
     r"'x'"),
    (marked('{"idenify": {}}'),
     r"manifest\.json: stages: unknown key 'idenify' \(did you mean 'identify'\?"),
    (marked('{"synthesize": {"inputs": "' + SHA + '", "outputs": {"k.yaml": 3}}}'),
     r"manifest\.json: stages\.synthesize\.outputs\.k\.yaml should be a sha256"),
    ('{"quadsyn_run": 1}', r"manifest\.json: missing required key 'stages'"),
])
def test_a_bad_manifest_records_nothing_and_says_why(tmp_path, text, match):
    path = tmp_path / "manifest.json"
    path.write_text(text)
    with pytest.warns(UserWarning, match=match):
        m = Manifest(path)
    assert m.data == {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Manifest(path, quiet=True).data == {}


def test_a_good_manifest_is_kept(tmp_path):
    data = {"validate": {"inputs": SHA, "outputs": {"metrics.json": SHA}}}
    path = tmp_path / "manifest.json"
    path.write_text(json.dumps({"quadsyn_run": 1, "stages": data}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Manifest(path).data == data


@pytest.mark.parametrize("text", ["{", '{"identify": {"inputs": "x", "outputs": {}}}',
                                  '{"idenify": {}}', "[]"])
def test_a_manifest_without_the_marker_is_refused_not_rewritten(tmp_path, text):
    path = tmp_path / "manifest.json"
    path.write_text(text)
    with pytest.raises(OutputError, match=r"manifest\.json: is not a quadsyn run manifest"):
        Manifest(path)
    assert path.read_text() == text
