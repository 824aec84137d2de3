"""The verdict across draws and plants: who wins a sweep and how sure that is, and whether the
winner changes from one scenario (or plant) to the next.

A sweep's winner is the controller best in the largest share of paired draws
(:func:`quadsyn.evaluate.sweep_stats.paired_ranking`); the verdict is *confident* when the
Wilson 95 % interval of that share lies above 1/2 (it beats all others in most realizations),
else it says the draws do not decide. Without a sweep the verdict is one nominal run's, and says
so. Scenarios with the same ``flight_plan`` (reference, initial state, duration, controllers,
steady window) differ only in their plant: a winner that changes among them is a ranking that
depends on the plant.
"""

from __future__ import annotations

from . import verdict

PLANT_WORDS = {"model": "the identified model", "rigid_body": "the rigid-body plant",
               "quadcopter": "the 12-state quadcopter"}


def winner(entry: dict) -> str:
    """The scenario's winner: of the sweep when there is one, else of the nominal run."""
    sr = entry.get("sweep_ranking")
    if sr and sr.get("best"):
        return sr["best"]
    return verdict.ranking(entry["controllers"], entry.get("rank_by")
                           or "steady_rmse.position")[0][0]


def sweep_sentence(scenario: str, entry: dict) -> str | None:
    """``scenario``'s verdict over its draws, or None without a sweep."""
    sr = entry.get("sweep_ranking")
    if not sr or not sr.get("draws"):
        return None
    key, n = sr["metric"], sr["draws"]
    ranked = sorted(sr["controllers"].items(), key=lambda kv: -kv[1]["wins"])
    best, b = ranked[0]
    lo, hi = b["interval"]
    s = (f"{scenario}, over {n} paired draws: {best} is best in {b['wins']:g} "
         f"({100 * b['p_best']:.0f} %, 95 % interval {100 * lo:.0f}–{100 * hi:.0f} %)")
    others = ", ".join(f"{c} {v['wins']:g}" for c, v in ranked[1:])
    if others:
        s += f", against {others}"
    s += (f"; {verdict.describe(key)} median / p95: "
          + ", ".join(f"{c} {verdict.shown(key, v['median'])} / {verdict.shown(key, v['p95'])}"
                      for c, v in ranked))
    s += (". Confident: it wins most realizations." if lo > 0.5 else
          ". Not decided by these draws: run more (--runs) before choosing on this scenario.")
    if sr.get("dropped"):
        s += f" {sr['dropped']} draw(s) with a failed run are left out of the pairing."
    return s


def summary_sentences(metrics: dict) -> list[str]:
    """The recipe-level verdict: which controller wins where, and whether that changes with
    the plant (same flight plan) or with the scenario."""
    scen = metrics["scenarios"]
    if not scen:
        return []
    wins = {s: winner(e) for s, e in scen.items()}
    out = []
    groups: dict[str, list[str]] = {}
    for s, e in scen.items():
        groups.setdefault(e.get("flight_plan") or s, []).append(s)
    for names in groups.values():
        if len(names) > 1 and len({wins[s] for s in names}) > 1:
            parts = [f"{wins[s]} wins on {PLANT_WORDS.get(scen[s]['plant'], scen[s]['plant'])}"
                     f" ({s})" for s in names]
            out.append(", ".join(parts) + ": the ranking depends on the plant. Choose on the "
                       "plant closest to the vehicle, or on the one that is not the design "
                       "model.")
    if len(set(wins.values())) == 1:
        w = next(iter(wins.values()))
        out.append(f"{w} wins every scenario ({len(wins)})." if len(wins) > 1 else
                   f"{w} wins the only scenario.")
    elif not out:
        same = len({tuple(sorted(e["controllers"])) for e in scen.values()}) == 1
        out.append(("The winner changes across scenarios: " if same else
                    "Winners by scenario (each flies its own set of controllers): ")
                   + ", ".join(f"{w} on {s}" for s, w in wins.items()) + ".")
    judged = [s for s, e in scen.items() if not (e.get("sweep_ranking") or {}).get("draws")]
    if judged:
        out.append("Judged on one nominal run (no sweep): " + ", ".join(judged)
                   + "; a sweep (--runs) gives each controller's chance of being best.")
    return out
