"""manifest.json read back is checked: a manifest that does not parse records nothing (every
stage runs again) and a warning names the file and the key; --force reruns without one."""

import json
import warnings

import pytest

from quadsyn.stages.run import Manifest

SHA = "0" * 64


@pytest.mark.parametrize("text, match", [
    ('{"identify": {"inputs": "x", "outputs": {}}}',
     r"manifest\.json: identify\.inputs should be a sha256 \(64 hex digits\) but is 'x'"),
    ('{"idenify": {}}', r"manifest\.json: unknown key 'idenify' \(did you mean 'identify'\?"),
    ('{"synthesize": {"inputs": "' + SHA + '", "outputs": {"k.yaml": 3}}}',
     r"manifest\.json: synthesize\.outputs\.k\.yaml should be a sha256"),
    ("{", r"manifest\.json: is not valid JSON"),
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
    path.write_text(json.dumps(data))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Manifest(path).data == data
