import numpy as np
import pytest

from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.logs.flightlog import DataWarning
from quadsyn.models.velocity import VelocityModel
from quadsyn.synthetic import TRUE_PARAMS, synthetic_log


@pytest.mark.parametrize("tau", [1.0, 1.4])
def test_long_delays_are_recovered(tau):
    delay = np.array([tau, tau - 0.3, 0.5 * tau, tau - 0.1])
    model = VelocityModel(TRUE_PARAMS, delay)
    logs = [synthetic_log(f"s{s}", duration_s=60, seed=s, model=model, noise=(0.02, 0.02),
                          jitter=0.2) for s in (1, 2)]
    r = identify(logs, IdentifyOptions())
    np.testing.assert_allclose(r.model.delay_s, delay, atol=0.02)
    np.testing.assert_allclose(r.model.params, TRUE_PARAMS, atol=0.02)


def test_a_forced_bound_warns_naming_the_axis():
    model = VelocityModel(TRUE_PARAMS, np.array([1.0, 0.2, 0.15, 0.09]))
    log = synthetic_log(duration_s=60, seed=4, model=model)
    with pytest.warns(DataWarning, match=r"axis u_l: the delay estimate 0.600 s ends at the "
                                         r"upper search bound delay_max_s = 0.6 s"):
        r = identify([log], IdentifyOptions(delay_max_s=0.6))
    assert r.model.delay_s[0] == pytest.approx(0.6)
    assert not any("u_m" in w for w in r.warnings)      # only the axis at the bound
