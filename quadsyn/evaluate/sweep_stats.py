"""Statistics of a Monte Carlo sweep: percentiles over the draws, and where a logged flight's own
errors fall against the band the draws predict (its calibration)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

PERCENTILES = {"p5": 5.0, "p50": 50.0, "p95": 95.0}
AXES = ("x", "y", "z", "psi")


def percentiles(values: Iterable[float]) -> dict:
    """{p5, p50, p95, mean} of the finite values (None where there are none)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if v.size == 0:
        return {**{k: None for k in PERCENTILES}, "mean": None}
    return {**{k: float(np.percentile(v, q)) for k, q in PERCENTILES.items()},
            "mean": float(v.mean())}


def summarize(draws: Sequence[dict], metrics: Sequence[str]) -> dict:
    """``{runs, failed, <metric>: {<axis>: {p5, p50, p95, mean}}}`` over successful draws.

    Each draw is a ``_guarded`` record (:func:`quadsyn.sim.sweep.run_draws`) whose value maps
    metric -> {axis: number}.
    """
    ok = [d["value"] for d in draws if d["ok"]]
    out: dict = {"runs": len(draws), "failed": len(draws) - len(ok)}
    for m in metrics:
        axes = sorted({a for v in ok for a in (v.get(m) or {})})
        out[m] = {a: percentiles(v[m][a] for v in ok if v.get(m)) for a in axes}
    return out


def where(value: float, band: dict) -> str:
    """Where a flown value falls against a sweep's band."""
    if value is None or band.get("p5") is None:
        return "–"
    if value < band["p5"]:
        return "below p5"
    if value > band["p95"]:
        return "above p95"
    return "inside p5–p95"


def flown_band(sweep: dict) -> tuple[str, dict]:
    """(metric, {axis: band}) the flown steady-window RMSE is compared with: the error of the
    pose the controller saw (``logged_steady_rmse``, what a log records) when the plant has a
    sensor, else the true pose's."""
    if sweep.get("logged_steady_rmse"):
        return "logged_steady_rmse", sweep["logged_steady_rmse"]
    return "steady_rmse", sweep["steady_rmse"]


def calibration(flown: dict, sweep: dict) -> dict:
    """Per axis: the flown value, the band, where it falls, the sharpness p95 / p5 and the
    ratio of the flown value to the band's median."""
    metric, band = flown_band(sweep)
    out = {"metric": metric, "draws": sweep["runs"] - sweep["failed"], "axes": {}}
    for a in AXES:
        b, v = band.get(a) or {}, flown["steady_rmse"].get(a)
        if v is None or b.get("p5") is None:
            continue
        out["axes"][a] = {"flown": v, "p5": b["p5"], "p50": b["p50"], "p95": b["p95"],
                          "where": where(v, b),
                          "sharpness": b["p95"] / b["p5"] if b["p5"] > 0 else None,
                          "flown_over_median": v / b["p50"] if b["p50"] > 0 else None}
    out["inside"] = sum(1 for c in out["axes"].values() if c["where"].startswith("inside"))
    return out


def wilson(k: float, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval (95 % for z = 1.96) of a proportion k / n."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def paired_ranking(table, scenario: str, key: str) -> dict | None:
    """Who is best across a sweep's draws, paired by draw (every controller of a scenario flies
    draw i on the same realization: the same seed, wind, noise and mismatch).

    ``table`` is the draws table, ``key`` the ranking criterion ``METRIC.AXIS`` (lower is
    better). A draw counts when every controller's run of it succeeded with a finite value;
    its winner takes 1 (a tie of k controllers: 1/k each). Returns ``{metric, draws, dropped,
    controllers: {name: {median, p95, wins, p_best, interval}}, best}`` with the Wilson 95 %
    interval of each share, or None when the criterion is not in the table."""
    col = key.replace(".", "_")
    if table is None or col not in table.columns:
        return None
    sub = table[table["scenario"] == scenario]
    if sub.empty:
        return None
    values = sub.pivot(index="draw", columns="controller", values=col).astype(float)
    ok = sub.pivot(index="draw", columns="controller", values="ok").fillna(False).astype(bool)
    keep = ok.all(axis=1) & np.isfinite(values).all(axis=1)
    v = values[keep].to_numpy()
    names = list(values.columns)
    n = int(v.shape[0])
    wins = np.zeros(len(names))
    for row in v:
        best = row == row.min()
        wins[best] += 1.0 / best.sum()
    out = {"metric": key, "draws": n, "dropped": int((~keep).sum()), "controllers": {}}
    for j, c in enumerate(names):
        col_v = values[c][ok[c] & np.isfinite(values[c])].to_numpy()
        out["controllers"][c] = {
            "median": float(np.median(col_v)) if col_v.size else None,
            "p95": float(np.percentile(col_v, 95)) if col_v.size else None,
            "wins": float(wins[j]), "p_best": float(wins[j] / n) if n else None,
            "interval": list(wilson(wins[j], n))}
    out["best"] = names[int(np.argmax(wins))] if n else None
    return out
