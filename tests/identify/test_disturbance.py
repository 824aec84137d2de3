
from quadsyn.identify.disturbance import gauss_markov
from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.synthetic import TRUE_DELAY, synthetic_log


def test_input_disturbance_sigma_and_correlation_time_within_10_percent():
    sigma, tau_c = 0.05, 0.3
    logs = [synthetic_log(f"s{s}", duration_s=600, seed=s, input_disturbance=(sigma, tau_c),
                          noise=(0.005, 0.005)) for s in (21, 22)]
    r = identify(logs, IdentifyOptions(delay=dict(zip(("u_l", "u_m", "u_n", "omega"),
                                                      TRUE_DELAY))))
    block = gauss_markov(r.model, logs)
    assert "Gauss-Markov" in block["method"]
    for a, v in block["axes"].items():
        assert abs(v["sigma"] / sigma - 1) < 0.10, (a, v)
        assert abs(v["tau_c_s"] / tau_c - 1) < 0.10, (a, v)


def test_no_disturbance_gives_white_or_small():
    log = synthetic_log(duration_s=60, seed=5, noise=(0.01, 0.01))
    r = identify([log], IdentifyOptions(delay=dict(zip(("u_l", "u_m", "u_n", "omega"),
                                                       TRUE_DELAY))))
    for v in gauss_markov(r.model, [log])["axes"].values():
        assert v["tau_c_s"] is None or v["sigma"] < 0.02
