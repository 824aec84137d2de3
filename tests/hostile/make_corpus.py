"""Write the committed hostile-input corpus tests/hostile/corpus/ and its manifest cases.yaml.

Run from the repository root: ``python tests/hostile/make_corpus.py``. Each case is a folder
``corpus/<id>/`` holding a recipe and the small files it names (logs, models, controllers); the
valid pieces they share are in ``corpus/_shared/``. The manifest lists per case its family, the
class of hostile input it stands for, the command line (run with the case folder as working
directory), the expected exit code and a regex that the stderr line must match. Things that
cannot be committed (a FIFO, a user's file inside ``--out``) are listed under ``setup`` and made
at test time. Everything is deterministic: running this again rewrites identical files.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import struct
import sys
from pathlib import Path

import numpy as np
import scipy.io as sio
import scipy.sparse as sp
import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
CORPUS = HERE / "corpus"          # main(target) writes elsewhere (the test's regeneration)
sys.path.insert(0, str(ROOT))

from quadsyn.controllers.artifact import seal  # noqa: E402
from quadsyn.synthetic import synthetic_flight  # noqa: E402

RATE_HZ, DURATION_S = 15.0, 8.0
CASES: list[dict] = []


def case(id_, family, cls, command, files=None, exit=2, stderr=".", setup=None, note=None):
    """Register one case; ``files`` maps a name in the case folder to its text or bytes."""
    assert all(c["id"] != id_ for c in CASES), id_
    entry = {"id": id_, "family": family, "class": cls, "command": command, "exit": exit,
             "stderr": stderr}
    if setup:
        entry["setup"] = setup
    if note:
        entry["note"] = note
    CASES.append(entry)
    folder = CORPUS / id_
    folder.mkdir(parents=True)
    for name, content in (files or {}).items():
        p = folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if callable(content):
            content(p)
        elif isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content)


# ---------------------------------------------------------------- the valid pieces they share

def flight():
    d = synthetic_flight(DURATION_S, RATE_HZ, seed=11, jitter=0.05, noise=(0.01, 0.005))
    return d


def csv_text(t, eta, mu, mu_ref, header=None):
    cols = header or ["t", "x", "y", "z", "psi", "u_l", "u_m", "u_n", "omega",
                      "u_l_ref", "u_m_ref", "u_n_ref", "omega_ref"]
    rows = [",".join(cols)]
    for k in range(len(t)):
        vals = [t[k], *eta[k], *mu[k], *mu_ref[k]]
        rows.append(",".join(f"{v:.5g}" for v in vals))
    return "\n".join(rows) + "\n"


MODEL = {
    "kind": "velocity", "structure": "diagonal",
    "params": {f"p{i}": v for i, v in enumerate(
        [0.155, 0.0, 0.169, 0.0, 0.319, 0.0, 0.0, 0.165, 0.970, 0.0, 0.955, 0.0, 0.971, 0.0,
         0.0, 0.0, 0.0, 1.0], start=1)},
    "delay_s": {"u_l": 0.25, "u_m": 0.22, "u_n": 0.08, "omega": 0.05},
    "point_of_interest": {"dx": 0.0, "dy": 0.0},
}
KIN = "{name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}"
LISSAJOUS = "{type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}"


def validate_section(dt=0.01, duration=2, reference=LISSAJOUS, controllers="[kin]",
                     initial="{eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}", plant="model"):
    return (f"validate:\n  dt: {dt}\n  scenarios:\n    - name: s\n      duration_s: {duration}\n"
            f"      reference: {reference}\n      initial: {initial}\n      plant: {plant}\n"
            f"      controllers: {controllers}\n")


def velocity_recipe(controllers=KIN, validate=None, name="c", model="../_shared/model.yaml"):
    text = f"name: {name}\nmodel: {model}\nsynthesize:\n  controllers:\n"
    for c in controllers if isinstance(controllers, list) else [controllers]:
        text += f"    - {c}\n"
    return text + (validate if validate is not None else validate_section())


def identify_recipe(log="../_shared/flight.csv", extra="", name="c"):
    return f"name: {name}\nidentify:\n  logs: [{log}]\n  holdout: 0.25\n{extra}"


def write_shared(d):
    shared = CORPUS / "_shared"
    shared.mkdir(parents=True)
    (shared / "flight.csv").write_text(csv_text(d["t"], d["eta"], d["mu"], d["mu_ref"]))
    (shared / "model.yaml").write_text(yaml.safe_dump(MODEL, sort_keys=False))
    return shared


# ---------------------------------------------------------------- MATLAB files (scipy.io)

def m100_vars(d):
    t = d["t"]
    return {"t": t[None, :], "dt": np.diff(np.append(t, t[-1] + 1 / RATE_HZ))[None, :],
            "h": d["eta"].T, "hp": d["v_world"].T, "ul_ref": d["mu_ref"][:, 0][None, :],
            "um_ref": d["mu_ref"][:, 1][None, :], "un_ref": d["mu_ref"][:, 2][None, :],
            "w_ref": d["mu_ref"][:, 3][None, :]}


MAT_HEADER = b"MATLAB 5.0 MAT-file, written by tests/hostile/make_corpus.py".ljust(116)


def mat_writer(variables):
    def write(path):
        sio.savemat(path, variables, do_compression=True)
        raw = bytearray(path.read_bytes())
        raw[:116] = MAT_HEADER                  # savemat dates its header: fixed, for git
        path.write_bytes(bytes(raw))
    return write


# ---------------------------------------------------------------- ULog files (written by hand)

_ULOG_TYPES = {"uint64_t": "Q", "float": "f"}


def ulog_bytes(topics: dict) -> bytes:
    """A minimal ULog (version 1): topics map name -> (fields [(type, name, count)], rows)."""
    out = bytearray(b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0))

    def msg(kind: bytes, payload: bytes):
        out.extend(struct.pack("<HB", len(payload), kind[0]) + payload)

    msg(b"B", bytes(16) + struct.pack("<3Q", 0, 0, 0))
    for name, (fields, _) in topics.items():
        spec = "".join(f"{t}[{n}] {f};" if n > 1 else f"{t} {f};" for t, f, n in fields)
        msg(b"F", f"{name}:{spec}".encode())
    for i, name in enumerate(topics):
        msg(b"A", struct.pack("<BH", 0, i) + name.encode())
    items = []
    for i, (fields, rows) in enumerate(topics.values()):
        fmt = "<" + "".join(_ULOG_TYPES[t] * n for t, _, n in fields)
        for row in rows:
            items.append((row[0], i, struct.pack(fmt, *row)))
    for _, i, payload in sorted(items, key=lambda r: (r[0], r[1])):
        msg(b"D", struct.pack("<H", i) + payload)
    return bytes(out)


def ulog_topics(d, *, local_fields=("x", "y", "z", "vx", "vy", "vz"), heading=True,
                q_size=4, repeat=1):
    """vehicle_local_position (NED), vehicle_attitude and trajectory_setpoint of flight ``d``."""
    ts = np.repeat(np.round(d["t"] * 1e6).astype(np.int64) + 1_000_000, repeat)
    eta, vw, mu_ref = (np.repeat(d[k], repeat, axis=0) for k in ("eta", "v_world", "mu_ref"))
    psi_ned = np.pi / 2 - eta[:, 3]
    ned = {"x": eta[:, 1], "y": eta[:, 0], "z": -eta[:, 2],
           "vx": vw[:, 1], "vy": vw[:, 0], "vz": -vw[:, 2]}
    lp_fields = [("uint64_t", "timestamp", 1)] + [("float", f, 1) for f in local_fields]
    lp_cols = [ned[f] for f in local_fields]
    if heading:
        lp_fields.append(("float", "heading", 1))
        lp_cols.append(psi_ned)
    lp_rows = [(int(ts[k]), *(float(c[k]) for c in lp_cols)) for k in range(len(ts))]
    half = psi_ned / 2
    q = np.column_stack([np.cos(half), 0 * half, 0 * half, np.sin(half)])[:, :q_size]
    att_rows = [(int(ts[k]), *map(float, q[k])) for k in range(len(ts))]
    c, s = np.cos(eta[:, 3]), np.sin(eta[:, 3])
    vx_w = c * mu_ref[:, 0] - s * mu_ref[:, 1]                 # ENU world-frame commands
    vy_w = s * mu_ref[:, 0] + c * mu_ref[:, 1]
    sp_rows = [(int(ts[k]), float(vy_w[k]), float(vx_w[k]), float(-mu_ref[k, 2]),
                float(-mu_ref[k, 3])) for k in range(len(ts))]
    return {
        "vehicle_local_position": (lp_fields, lp_rows),
        "vehicle_attitude": ([("uint64_t", "timestamp", 1), ("float", "q", q_size)], att_rows),
        "trajectory_setpoint": ([("uint64_t", "timestamp", 1), ("float", "vx", 1),
                                 ("float", "vy", 1), ("float", "vz", 1),
                                 ("float", "yawspeed", 1)], sp_rows),
    }


# ---------------------------------------------------------------- the cases

def recipe_cases():
    fam = "recipe"
    ok = identify_recipe()
    case("recipe-latin1", fam, "text decoding", ["check", "r.yaml"],
         {"r.yaml": "# r\xe9glage\nname: caf\xe9\n".encode("latin-1") + ok.encode()[8:]},
         stderr=r"r\.yaml.*UTF-8")
    case("recipe-utf16", fam, "text decoding", ["check", "r.yaml"],
         {"r.yaml": ok.encode("utf-16")}, stderr=r"r\.yaml.*UTF-8")
    case("recipe-binary", fam, "text decoding", ["identify", "r.yaml"],
         {"r.yaml": bytes(range(256)) * 4}, stderr=r"r\.yaml")
    nine = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n"
        for i in range(8))
    for cmd in ("run", "synthesize", "check"):
        case(f"recipe-alias-bomb-{cmd}", fam, "YAML construction", [cmd, "r.yaml"],
             {"r.yaml": velocity_recipe() + nine}, stderr=r"r\.yaml.*alias")
    case("recipe-alias-bomb-in-name", fam, "YAML construction", ["check", "r.yaml"],
         {"r.yaml": nine + "name: *i\n" + velocity_recipe().split("\n", 1)[1]},
         stderr=r"r\.yaml.*alias")
    case("recipe-deep-lists", fam, "YAML construction", ["check", "r.yaml"],
         {"r.yaml": "name: c\nvehicle: " + "[" * 10000 + "]" * 10000 + "\n"},
         stderr=r"r\.yaml.*(nest|deep)")
    case("recipe-deep-mappings", fam, "YAML construction", ["synthesize", "r.yaml"],
         {"r.yaml": "name: c\nsynthesize: " + "{a: " * 10000 + "1" + "}" * 10000 + "\n"},
         stderr=r"r\.yaml.*(nest|deep)")
    case("recipe-duplicate-key", fam, "YAML construction", ["check", "r.yaml"],
         {"r.yaml": velocity_recipe() + "name: d\n"}, stderr=r"r\.yaml.*duplicate key 'name'")
    case("recipe-duplicate-nested-key", fam, "YAML construction", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe(
             "{name: kin, type: kinematic, K1: [1, 1, 1, 1], K1: [2, 2, 2, 2]}")},
         stderr=r"duplicate key 'K1'")
    case("recipe-python-tag", fam, "YAML construction", ["check", "r.yaml"],
         {"r.yaml": "name: !!python/object/apply:os.system ['true']\n"},
         stderr=r"r\.yaml")
    case("recipe-huge-file", fam, "YAML construction", ["check", "r.yaml"],
         {"r.yaml": "name: c\n#" + "x" * 64 + "\n"},
         note="the 5 MB variant is made at test time (setup pad)",
         setup={"pad": {"r.yaml": 5 * 1024 * 1024}}, stderr=r"r\.yaml.*(MB|bytes|large)")
    case("recipe-not-a-mapping", fam, "field types", ["check", "r.yaml"],
         {"r.yaml": "- name: c\n"}, stderr=r"r\.yaml.*mapping")
    case("recipe-empty", fam, "field types", ["check", "r.yaml"], {"r.yaml": ""},
         stderr=r"r\.yaml")
    case("name-list", fam, "field types", ["check", "r.yaml"],
         {"r.yaml": ok.replace("name: c", "name: [a, b]")}, stderr=r"name")
    case("controller-name-list", fam, "field types", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe(KIN.replace("name: kin", "name: [kin, dyn]"))},
         stderr=r"controllers\[0\]\.name")
    case("controller-name-mapping", fam, "field types", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe(KIN.replace("name: kin", "name: {a: 1}"))},
         stderr=r"controllers\[0\]\.name")
    case("scenario-controller-list", fam, "field types", ["validate", "r.yaml"],
         {"r.yaml": velocity_recipe(validate=validate_section(controllers="[[kin]]"))},
         stderr=r"scenarios\[0\]\.controllers")
    case("scenario-controller-mapping", fam, "field types", ["validate", "r.yaml"],
         {"r.yaml": velocity_recipe(validate=validate_section(controllers="[{kin: 1}]"))},
         stderr=r"scenarios\[0\]\.controllers")
    sil = validate_section() + "      implementation: "
    case("scenario-implementation-unknown", fam, "field types", ["validate", "r.yaml"],
         {"r.yaml": velocity_recipe(validate=sil + "fortran\n")},
         stderr=r"scenarios\[0\]\.implementation")
    case("scenario-implementation-list", fam, "field types", ["validate", "r.yaml"],
         {"r.yaml": velocity_recipe(validate=sil + "[c, python]\n")},
         stderr=r"scenarios\[0\]\.implementation")
    case("dyn-kinematic-list", fam, "field types", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe([KIN, "{name: dyn, type: dynamic_compensation, "
                                     "kinematic: [kin], K3: [1, 1, 1, 1], K4: [1, 1, 1, 1]}"])},
         stderr=r"controllers\[1\]\.kinematic")
    case("name-nul", fam, "field types", ["check", "r.yaml"],
         {"r.yaml": ok.replace("name: c", 'name: "a\\0b"')}, stderr=r"name")
    case("controller-name-nul", fam, "field types", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe(KIN.replace("name: kin", 'name: "k\\0in"'))},
         stderr=r"controllers\[0\]\.name")
    case("name-too-long", fam, "field types", ["identify", "r.yaml"],
         {"r.yaml": ok.replace("name: c", "name: " + "n" * 300)}, stderr=r"name")
    case("log-path-too-long", fam, "field types", ["identify", "r.yaml"],
         {"r.yaml": identify_recipe(log="l" * 300 + ".csv")}, stderr=r"identify\.logs\[0\]")
    case("log-path-nul", fam, "field types", ["identify", "r.yaml"],
         {"r.yaml": identify_recipe(log='"a\\0.csv"')}, stderr=r"identify\.logs\[0\]")
    case("model-path-too-long", fam, "field types", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe(model="m" * 5000 + ".yaml")}, stderr=r"model")
    case("long-value-quoted", fam, "field types", ["check", "r.yaml"],
         {"r.yaml": ok + "  structure: " + "w" * 5000 + "\n"},
         stderr=r"identify\.structure")
    case("name-dotdot", fam, "names and paths", ["identify", "r.yaml"],
         {"r.yaml": ok.replace("name: c", 'name: ".."')}, stderr=r"name should be a name")
    case("name-slash", fam, "names and paths", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe(name="a/../../b")}, stderr=r"name should be a name")
    case("controller-name-dotdot", fam, "names and paths", ["synthesize", "r.yaml"],
         {"r.yaml": velocity_recipe(KIN.replace("name: kin", 'name: ".."'))},
         stderr=r"controllers\[0\]\.name")
    case("scenario-name-dotdot", fam, "names and paths", ["validate", "r.yaml"],
         {"r.yaml": velocity_recipe().replace("- name: s\n", "- name: '../../x'\n")},
         stderr=r"scenarios\[0\]\.name should be a name")
    case("name-only", fam, "names and paths", ["run", "r.yaml"], {"r.yaml": "name: c\n"},
         stderr=r"no simulate_log, identify, synthesize or validate section")
    case("nmpc-ipopt-name", fam, "names and paths", ["run", "r.yaml", "--out", "out"],
         {"r.yaml": velocity_recipe(
             "{name: nmpc-ipopt, type: lyapunov_nmpc, horizon_s: 0.5, steps: 5, "
             "Q: [1, 1, 1, 1], R: [0.1, 0.1, 0.1, 0.1], u_min: [-2, -2, -2, -5], "
             "u_max: [2, 2, 2, 5], solver: ipopt}",
             validate=validate_section(duration=0.5, controllers="[nmpc-ipopt]"))},
         exit=0, stderr=None)
    case("nmpc-fast-name", fam, "names and paths", ["run", "r.yaml", "--out", "out"],
         {"r.yaml": velocity_recipe(
             "{name: nmpc-fast, type: lyapunov_nmpc, horizon_s: 0.5, steps: 5, "
             "Q: [1, 1, 1, 1], R: [0.1, 0.1, 0.1, 0.1], u_min: [-2, -2, -2, -5], "
             "u_max: [2, 2, 2, 5], solver: fast}",
             validate=validate_section(duration=0.5, controllers="[nmpc-fast]"))},
         exit=0, stderr=None)


def range_cases():
    fam, cls = "recipe", "numeric ranges"
    for id_, extra, key in (
            ("holdout-1e-9", "  holdout: 1e-9\n", r"identify\.holdout"),
            ("holdout-1", "  holdout: 1\n", r"identify\.holdout"),
            ("filter-lambda-1e9", "  filter_lambda: 1e9\n", r"identify\.filter_lambda"),
            ("delay-1e9", "  delay: {u_l: 1e9, u_m: 0.2, u_n: 0.1, omega: 0.1}\n",
             r"identify\.delay"),
            ("delay-negative", "  delay: {u_l: -0.2, u_m: 0.2, u_n: 0.1, omega: 0.1}\n",
             r"identify\.delay"),
            ("delay-max-1e9", "  delay_max_s: 1e9\n", r"identify\.delay_max_s"),
            ("filter-lambda-nan", "  filter_lambda: .nan\n", r"identify\.filter_lambda")):
        text = identify_recipe().replace("  holdout: 0.25\n", "") + extra
        case(id_, fam, cls, ["identify", "r.yaml"], {"r.yaml": text}, stderr=key)
    nmpc = ("{{name: nmpc, type: lyapunov_nmpc, horizon_s: {h}, steps: {n}, Q: [1, 1, 1, 1], "
            "R: [0.1, 0.1, 0.1, 0.1], u_min: [-2, -2, -2, -5], u_max: [2, 2, 2, 5]{extra}}}")
    lmpc = "{{name: lmpc, type: linear_mpc, Ts: {ts}, N: {n}}}"
    hover = ("{type: setpoint, position: [0, 0, 0], yaw: 0}", "{position: [1, 0, 0], yaw: 0}")
    for id_, cmd, ctrl, val, key in (
            ("validate-dt-1e-9", "validate", KIN, validate_section(dt="1e-9"), r"validate\.dt"),
            ("validate-dt-0", "validate", KIN, validate_section(dt=0), r"validate\.dt"),
            ("period-1e-9", "validate", KIN.replace("}", ", period_s: 1e-9}"), None,
             r"controllers\[0\]\.period_s"),
            ("duration-3600-dt-1e-5", "validate", KIN,
             validate_section(dt="1e-5", duration=3600), r"duration_s|steps"),
            ("duration-1e9", "validate", KIN, validate_section(duration="1e9"),
             r"duration_s"),
            ("amplitude-1e308", "validate", KIN, validate_section(
                reference="{type: lissajous, x: [1e308, 0.4, 0], y: [1, 0.8, 0], "
                "z: [0.5, 0.2, 1], psi: 0}"), r"reference"),
            ("steady-after-nan", "validate", KIN, validate_section(
                duration="2\n      steady_after_s: .nan"), r"steady_after_s should be finite"),
            ("initial-1e300", "validate", KIN, validate_section(
                initial="{eta: [1e300, 0, 1, 0], mu: [0, 0, 0, 0]}"), r"initial"),
            ("nmpc-horizon-1e9", "synthesize", nmpc.format(h="1e9", n=20, extra=""), None,
             r"controllers\[0\]\.horizon_s"),
            ("nmpc-steps-100000", "synthesize", nmpc.format(h=1, n=100000, extra=""), None,
             r"controllers\[0\]\.steps"),
            ("nmpc-period-1e-9", "synthesize",
             nmpc.format(h=1, n=20, extra=", period_s: 1e-9"), None,
             r"controllers\[0\]\.period_s")):
        case(id_, fam, cls, [cmd, "r.yaml"],
             {"r.yaml": velocity_recipe(ctrl, validate=val)}, stderr=key)
    for id_, ts, n, key in (("lmpc-ts-1e9", "1e9", 20, "Ts"), ("lmpc-ts-1e-6", "1e-6", 20, "Ts"),
                            ("lmpc-n-1e6", "0.05", 1000000, r"N\b")):
        text = (f"name: c\nsynthesize:\n  controllers:\n    - {lmpc.format(ts=ts, n=n)}\n"
                + validate_section(reference=hover[0], initial=hover[1], plant="rigid_body",
                                   controllers="[lmpc]"))
        case(id_, fam, cls, ["synthesize", "r.yaml"], {"r.yaml": text},
             stderr=rf"controllers\[0\]\.{key}")


def csv_cases(d):
    fam = "csv"
    t, eta, mu, mu_ref = d["t"], d["eta"], d["mu"], d["mu_ref"]
    r = identify_recipe(log="log.csv")

    def one(id_, cls, text, stderr, exit=2, recipe=r, cmd="identify"):
        files = {"r.yaml": recipe}
        if text is not None:
            files["log.csv"] = text
        case(id_, fam, cls, [cmd, "r.yaml", "--out", "out"], files, exit=exit, stderr=stderr)

    one("csv-valid", "control (accepted)", None, None, exit=0,
        recipe=identify_recipe())
    one("csv-empty", "missing fields", "", r"log\.csv.*(empty|readable|no columns)")
    one("csv-header-only", "missing fields", "t,x,y,z,psi\n", r"log\.csv")
    one("csv-missing-column", "missing fields",
        csv_text(t, eta, mu, mu_ref).replace("t,x,y,z,", "t,x,y,zz,"), r"missing column 'z'")
    one("csv-non-numeric", "log encodings",
        csv_text(t, eta, mu, mu_ref).replace("\n0,", "\nabc,", 1), r"column 't'.*non-numeric")
    one("csv-latin1", "text decoding",
        csv_text(t, eta, mu, mu_ref).replace("t,x", "t\xe9,x").encode("latin-1"), r"log\.csv")
    one("csv-1e300-column", "numeric ranges",
        csv_text(t, eta, mu * 0 + 1e300, mu_ref), r"log\.csv")
    one("csv-inf-column", "numeric ranges",
        csv_text(t, eta, mu, mu_ref * 0 + np.inf), r"log\.csv.*(NaN|inf)")
    for id_, scale, guess in (("csv-time-ms", 1e3, "milliseconds"),
                              ("csv-time-us", 1e6, "microseconds")):
        one(id_, "time units", csv_text(t * scale, eta, mu, mu_ref), guess)
    one("csv-time-index", "time units",
        csv_text(np.arange(len(t), dtype=float), eta, mu, mu_ref), "sample index")
    one("csv-time-ns", "time units", csv_text(t * 1e9, eta, mu, mu_ref), "median sample period")
    one("csv-yaw-degrees", "plausibility", csv_text(
        t, np.column_stack([eta[:, :3], np.rad2deg(eta[:, 3])]), mu, mu_ref), "degrees")
    one("csv-velocity-swapped", "plausibility",
        csv_text(t, eta, mu * 10, mu_ref), r"derivative of the logged position")
    one("csv-decreasing-time", "plausibility",
        csv_text(t[::-1], eta, mu, mu_ref), r"not increasing")
    td = t.copy()
    td[[10, 30, 31, 70]] = td[[9, 29, 29, 69]]                  # four duplicated timestamps
    one("csv-duplicated-timestamps", "plausibility", csv_text(td, eta, mu, mu_ref),
        r"duplicated timestamp", exit=0)
    one("csv-time-nominal", "field types", None,
        r"identify\.logs\[0\]\.time is nominal, but a csv log",
        recipe=identify_recipe() + "  time: nominal\n")
    one("csv-too-short", "missing fields",
        csv_text(t[:20], eta[:20], mu[:20], mu_ref[:20]), r"too short")
    ref = "{type: csv, path: ref.csv}"
    for id_, text, stderr in (("refcsv-empty", "", r"reference\.path"),
                              ("refcsv-non-numeric", "t,x,y,z,psi\n0,a,b,c,d\n1,1,1,1,1\n"
                               "2,1,1,1,1\n3,1,1,1,1\n", r"reference\.path.*numbers"),
                              ("refcsv-latin1", "t,x,y,z,psi\n0,1,1,1,1\n1,1,1,1,1\n"
                               "2,1,1,1,1\n3,1,1,1,\xe9\n", r"reference\.path")):
        case(id_, fam, "reference CSV", ["validate", "r.yaml"],
             {"r.yaml": velocity_recipe(validate=validate_section(reference=ref)),
              "ref.csv": text.encode("latin-1")}, stderr=stderr)


def mat_cases(d):
    fam = "mat"
    base = m100_vars(d)
    r = identify_recipe(log="log.mat")
    case("mat-valid", fam, "control (accepted)", ["identify", "r.yaml", "--out", "out"],
         {"r.yaml": r, "log.mat": mat_writer(base)}, exit=0, stderr=None)
    encodings = {
        "string": (lambda v: np.array(["abc"]), "text"),
        "cell": (lambda v: np.array([[v, v]], dtype=object), "cell"),
        "struct": (lambda v: {"a": v}, "struct"),
        "sparse": (lambda v: sp.csc_matrix(v), "sparse"),
        "complex": (lambda v: v + 1j, "complex"),
        "empty": (lambda v: np.zeros((0, 0)), "empty"),
    }
    for enc, (fn, word) in encodings.items():
        for var in ("h", "dt") if enc in ("complex", "sparse") else ("h",):
            v = dict(base)
            v[var] = fn(v[var])
            case(f"mat-{enc}-{var}", fam, "log encodings",
                 ["identify", "r.yaml", "--out", "out"],
                 {"r.yaml": r, "log.mat": mat_writer(v)}, stderr=rf"'{var}'.*{word}")
    v = dict(base)
    del v["hp"]
    case("mat-missing-variable", fam, "missing fields", ["identify", "r.yaml"],
         {"r.yaml": r, "log.mat": mat_writer(v)}, stderr=r"hp")
    v = dict(base)
    v["dt"] = v["dt"] * 1e3
    case("mat-dt-ms", fam, "time units", ["identify", "r.yaml"],
         {"r.yaml": r, "log.mat": mat_writer(v)}, stderr=r"milliseconds")
    v = dict(base)
    v["t"] = np.arange(v["t"].shape[1], dtype=float)[None, :]
    case("mat-t-index-nominal", fam, "time units", ["identify", "r.yaml"],
         {"r.yaml": r + "  time: nominal\n", "log.mat": mat_writer(v)}, stderr=r"sample index")
    v = dict(base)
    v["h"] = v["h"][:, :40]
    case("mat-short-variable", fam, "missing fields", ["identify", "r.yaml"],
         {"r.yaml": r, "log.mat": mat_writer(v)}, stderr=r"log\.mat")
    case("mat-not-a-mat", fam, "text decoding", ["identify", "r.yaml"],
         {"r.yaml": r, "log.mat": "name: this is text, not MATLAB\n"}, stderr=r"log\.mat")
    raw = bytearray()
    mat_writer(base)(CORPUS / "_tmp.mat")
    raw = (CORPUS / "_tmp.mat").read_bytes()
    (CORPUS / "_tmp.mat").unlink()
    case("mat-truncated", fam, "log encodings", ["identify", "r.yaml"],
         {"r.yaml": r, "log.mat": raw[: len(raw) // 2]}, stderr=r"log\.mat")


def ulog_cases(d):
    fam = "ulog"
    r = identify_recipe(log="log.ulg")

    def one(id_, cls, topics, stderr, exit=2):
        case(id_, fam, cls, ["identify", "r.yaml", "--out", "out"],
             {"r.yaml": r, "log.ulg": ulog_bytes(topics)}, exit=exit, stderr=stderr)

    one("ulog-valid", "control (accepted)", ulog_topics(d), None, exit=0)
    one("ulog-missing-position", "missing fields", ulog_topics(d, local_fields=("vx", "vy", "vz")),
        r"vehicle_local_position.*\bx\b")
    one("ulog-missing-velocity", "missing fields", ulog_topics(d, local_fields=("x", "y", "z")),
        r"vehicle_local_position.*vx")
    one("ulog-missing-q3", "missing fields", ulog_topics(d, heading=False, q_size=3),
        r"vehicle_attitude.*q\[3\]")
    topics = ulog_topics(d)
    fields, rows = topics["trajectory_setpoint"]
    topics["trajectory_setpoint"] = (fields[:2], [row[:2] for row in rows])
    one("ulog-setpoint-without-velocity", "missing fields", topics, r"vx, vy, vz")
    topics = ulog_topics(d)
    del topics["trajectory_setpoint"]
    one("ulog-no-setpoints", "missing fields", topics, r"no velocity setpoints")
    one("ulog-duplicated-timestamps", "plausibility", ulog_topics(d, repeat=2),
        r"duplicated timestamp", exit=0)
    topics = ulog_topics(d)
    fields, rows = topics["vehicle_local_position"]
    topics["vehicle_local_position"] = (fields, rows[:5])
    one("ulog-too-short", "missing fields", topics, r"too short")
    case("ulog-garbage", fam, "log encodings", ["identify", "r.yaml"],
         {"r.yaml": r, "log.ulg": b"ULog\x01\x12\x35\x01" + bytes(range(256)) * 8},
         stderr=r"log\.ulg")


def mat73_writer(variables):
    def write(path):
        sys.path.insert(0, str(HERE.parent / "logs"))
        from mat73 import write_mat73  # h5py, MATLAB's layout (deterministic bytes)
        write_mat73(path, variables)
    return write


def inspect_cases(d):
    """quadsyn inspect, MATLAB v7.3, ULog remapping and check looking inside the logs."""
    garbage = b"ULog\x01\x12\x35\x01" + bytes(range(256)) * 8
    case("inspect-ulog-garbage", "ulog", "log encodings", ["inspect", "log.ulg", "--json"],
         {"log.ulg": garbage}, stderr=r"log\.ulg: not a readable ULog file")
    case("inspect-format-unknown", "file kinds", "names and paths",
         ["inspect", "log.ulg", "--format", "xls"], {"log.ulg": garbage},
         stderr=r"--format should be one of auto, csv, mat, ulog, rosbag but is 'xls'")
    case("mat73-valid", "mat", "control (accepted)", ["check", "r.yaml"],
         {"r.yaml": identify_recipe(log="log.mat"), "log.mat": mat73_writer(m100_vars(d))},
         exit=0, stderr=None)

    def truncated(path):
        mat73_writer(m100_vars(d))(path)
        raw = path.read_bytes()
        path.write_bytes(raw[: len(raw) // 2])
    case("inspect-mat73-truncated", "mat", "log encodings", ["inspect", "log.mat"],
         {"log.mat": truncated}, stderr=r"log\.mat: not a readable MATLAB file")
    r = identify_recipe(log="log.ulg").replace(
        "  logs: [log.ulg]\n", "  logs:\n    - path: log.ulg\n"
        "      topics: {trajectory_setpoint: my_setpoint}\n")
    case("check-ulog-remapped-topic-missing", "ulog", "missing fields", ["check", "r.yaml"],
         {"r.yaml": r, "log.ulg": ulog_bytes(ulog_topics(d))},
         stderr=r"log\.ulg: identify\.logs\[0\]: identify would refuse this log: commands: "
                r"missing topic my_setpoint")
    case("recipe-ulog-field-not-a-name", "recipe", "field types", ["check", "r.yaml"],
         {"r.yaml": identify_recipe(extra="  fields: {trajectory_setpoint: {vx: 3}}\n")},
         stderr=r"identify\.fields\.trajectory_setpoint\.vx should be the log's field name "
                r"but is 3")


def model_cases():
    fam = "model yaml"
    r = velocity_recipe(model="m.yaml")
    bare = velocity_recipe().replace("model: ../_shared/model.yaml\n", "")

    def one(id_, cls, model, stderr):
        text = model if isinstance(model, (str, bytes)) else yaml.safe_dump(model)
        case(id_, fam, cls, ["synthesize", "r.yaml"], {"r.yaml": r, "m.yaml": text},
             stderr=stderr)

    def edit(fn):
        m = yaml.safe_load(yaml.safe_dump(MODEL))
        fn(m)
        return m

    one("model-latin1", "text decoding",
        ("# mod\xe8le\n" + yaml.safe_dump(MODEL)).encode("latin-1"), r"m\.yaml.*UTF-8")
    one("model-missing-params", "missing fields", edit(lambda m: m.pop("params")),
        r"m\.yaml.*params")
    one("model-missing-p5", "missing fields", edit(lambda m: m["params"].pop("p5")),
        r"m\.yaml.*p5")
    one("model-missing-delay", "missing fields",
        edit(lambda m: m["delay_s"].pop("omega")), r"m\.yaml: delay_s should map")
    one("model-negative-delay", "numeric ranges",
        edit(lambda m: m["delay_s"].update(u_l=-0.1)), r"m\.yaml.*delay_s")
    one("model-delay-1e9", "numeric ranges",
        edit(lambda m: m["delay_s"].update(u_l=1e9)), r"m\.yaml.*delay_s")
    one("model-param-string", "field types",
        edit(lambda m: m["params"].update(p1="fast")), r"m\.yaml.*p1")
    one("model-param-nan", "numeric ranges",
        edit(lambda m: m["params"].update(p1=float("nan"))), r"m\.yaml.*p1")
    one("model-param-list", "field types",
        edit(lambda m: m["params"].update(p9=[1, 2])), r"m\.yaml.*p9")
    one("model-kind-wrong", "field types", edit(lambda m: m.update(kind="banana")),
        r"m\.yaml.*kind")
    one("model-not-mapping", "field types", "- 1\n- 2\n", r"m\.yaml.*mapping")
    one("model-alias-bomb", "YAML construction", "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n"
        for i in range(8)), r"m\.yaml.*alias")
    # physically impossible values (issue 20): every axis, each kind of term
    for axis, (m, c) in zip(("u_l", "u_m", "u_n", "omega"),
                            (("p1", "p9"), ("p3", "p11"), ("p5", "p13"), ("p8", "p18"))):
        one(f"model-negative-inertia-{axis}", "physical bounds",
            edit(lambda d, m=m: d["params"].update({m: -0.2})),
            rf"m\.yaml: params\.{m} should be positive \(an inertia term")
        one(f"model-negative-drag-{axis}", "physical bounds",
            edit(lambda d, c=c: d["params"].update({c: -0.5})),
            rf"m\.yaml: params\.{c} should be non-negative \(a drag term")
    one("model-zero-inertia", "physical bounds", edit(lambda d: d["params"].update(p5=0.0)),
        r"m\.yaml: the inertia matrix M of eq\. 20 is singular: params\.p5 is 0")
    for name, value in (("p9", 1e308), ("p1", 1e5), ("p2", -1e12), ("p14", 3e4)):
        one(f"model-{name}-{value:g}".replace("+", ""), "physical bounds",
            edit(lambda d, n=name, v=value: d["params"].update({n: v})),
            rf"m\.yaml: params\.{name} should be at most 10000 in magnitude")
    one("model-param-400-digits", "numeric ranges",
        edit(lambda d: d["params"].update(p9=int("9" * 400))),
        r"m\.yaml: params\.p9 should be a finite number but is an integer of about 400 digits")
    one("model-stderr-negative", "physical bounds",
        edit(lambda d: d.update(stderr={"p1": -0.01, "p9": 0.01})),
        r"m\.yaml: stderr\.p1 should be non-negative")
    one("model-stderr-delay-negative", "physical bounds",
        edit(lambda d: d.update(stderr_delay_s={"u_l": 0.01, "u_m": -1.0})),
        r"m\.yaml: stderr_delay_s\.u_m should be non-negative")
    # quadsyn export MODEL.yaml --format (issue 21): a handful
    m_yaml = yaml.safe_dump(MODEL)
    case("export-model-format-unknown", fam, "field types",
         ["export", "m.yaml", "--format", "simulink", "--out", "o"], {"m.yaml": m_yaml},
         stderr=r"--format should be one of python-control, matlab, json but is 'simulink'")
    case("export-model-without-format", fam, "missing fields",
         ["export", "m.yaml", "--out", "o"], {"m.yaml": m_yaml},
         stderr=r"m\.yaml: is a model file: --format python-control, matlab or json")
    case("export-model-dev-null", fam, "file kinds",
         ["export", "/dev/null", "--format", "json", "--out", "o"], {},
         stderr=r"/dev/null: is not a regular file \(expected a model\.yaml\)")
    from quadsyn.models.equations import equations_block
    from quadsyn.models.velocity import VelocityModel
    with_block = {**MODEL, "equations": equations_block(VelocityModel.from_dict(MODEL)),
                  "format": 2}
    edited = yaml.safe_load(yaml.safe_dump(with_block))
    edited["params"]["p9"] = 0.5                  # params edited, the equations block not
    case("export-model-equations-disagree", fam, "plausibility",
         ["export", "m.yaml", "--format", "matlab", "--out", "o"],
         {"m.yaml": yaml.safe_dump(edited, sort_keys=False)},
         stderr=r"m\.yaml: equations\.axes\.u_l\.transfer_function\.den\[1\] is 0\.97 but "
                r"params, delay_s and point_of_interest give 0\.5")
    case("model-is-dev-null", fam, "file kinds",
         ["synthesize", "r.yaml", "--model", "/dev/null"], {"r.yaml": bare},
         stderr=r"/dev/null.*regular file")
    case("model-is-directory", fam, "file kinds", ["synthesize", "r.yaml", "--model", "."],
         {"r.yaml": bare}, stderr=r"\.: is a folder")
    case("model-is-fifo", fam, "file kinds", ["synthesize", "r.yaml", "--model", "m.fifo"],
         {"r.yaml": bare}, setup={"fifo": "m.fifo"}, stderr=r"m\.fifo.*regular file")


def controller_cases(kin_yaml: str):
    fam = "controller yaml"
    r = velocity_recipe()

    def one(id_, cls, text, stderr):
        case(id_, fam, cls, ["validate", "r.yaml", "--controllers", "ctrl"],
             {"r.yaml": r, "ctrl/kin.yaml": text}, stderr=stderr)

    def edit(fn):
        c = yaml.safe_load(kin_yaml)
        fn(c)
        return yaml.safe_dump(c, sort_keys=False)

    one("controller-latin1", "text decoding",
        ("# r\xe9gl\xe9\n" + kin_yaml).encode("latin-1"), r"kin\.yaml.*UTF-8")
    one("controller-missing-K1", "missing fields", edit(lambda c: c.pop("K1")),
        r"kin\.yaml.*K1")
    one("controller-missing-model", "missing fields", edit(lambda c: c.pop("model")),
        r"kin\.yaml.*model")
    one("controller-missing-period", "missing fields", edit(lambda c: c.pop("period_s")),
        r"kin\.yaml.*period_s")
    one("controller-negative-delay", "numeric ranges",
        edit(lambda c: c["model"]["delay_s"].update(u_l=-0.3)), r"kin\.yaml.*delay_s")
    one("controller-K1-string", "field types", edit(lambda c: c.update(K1="big")),
        r"kin\.yaml.*(K1|big)")
    one("controller-K2-short", "field types", edit(lambda c: c.update(K2=[1, 2])),
        r"kin\.yaml.*(K2|shape)")
    one("controller-period-1e-9", "numeric ranges", edit(lambda c: c.update(period_s=1e-9)),
        r"kin\.yaml.*period_s")
    one("controller-type-changed", "field types", edit(lambda c: c.update(type="banana")),
        r"kin\.yaml.*'banana'")
    one("controller-name-changed", "names and paths", edit(lambda c: c.update(name="../x")),
        r"kin\.yaml: name should be a name .* but is '\.\./x'")
    one("controller-duplicate-key", "YAML construction", kin_yaml + "K1: [3, 3, 3, 3]\n",
        r"kin\.yaml.*duplicate key 'K1'")
    one("controller-empty", "missing fields", "", r"kin\.yaml")
    for id_, cls, fn, stderr in (
            ("export-period-1e-9", "numeric ranges", lambda c: c.update(period_s=1e-9),
             r"kin\.yaml: period_s should be at least 0\.001"),
            ("export-missing-K1", "missing fields", lambda c: c.pop("K1"),
             r"kin\.yaml: missing required key 'K1'"),
            ("export-negative-delay", "numeric ranges",
             lambda c: c["model"]["delay_s"].update(u_l=-0.3), r"kin\.yaml.*delay_s\.u_l")):
        case(id_, fam, cls, ["export", "ctrl/kin.yaml", "--out", "o"],
             {"ctrl/kin.yaml": edit(fn)}, stderr=stderr)
    tampered_controller_cases(kin_yaml, r, edit)
    case("controller-from-another-recipe", fam, "stale results",
         ["validate", "r.yaml", "--controllers", "ctrl"],
         {"r.yaml": velocity_recipe(KIN.replace("K2: [2, 2, 2, 10]", "K2: [3, 3, 3, 10]")),
          "ctrl/kin.yaml": kin_yaml},
         stderr=r"ctrl/kin\.yaml: was synthesized from a different entry than r\.yaml "
                r"synthesize\.controllers\[0\]")
    seal_edits = (
        ("recipe-entry-removed", "stale results", lambda c: c.pop("recipe_entry"),
         r"ctrl/kin\.yaml: its content is not what it was synthesized with"),
        ("recipe-entry-removed-resealed", "stale results", _resealed_without_entry,
         r"ctrl/kin\.yaml: has no recipe_entry"),
        ("seal-removed", "tampered artifacts", lambda c: c.pop("content_sha256"),
         r"ctrl/kin\.yaml: has no content_sha256 \(the seal synthesize writes"),
        # a gain and its certificate margin edited together: every margin agrees, the seal not
        ("gain-and-margin-edited", "tampered artifacts", _gain_and_margin,
         r"ctrl/kin\.yaml: its content is not what it was synthesized with "
         r"\(content_sha256 [0-9a-f]{12}\.\.\., the content's [0-9a-f]{12}\.\.\.\)"))
    for id_, cls, fn, stderr in seal_edits:
        case(f"controller-{id_}", fam, cls, ["validate", "r.yaml", "--controllers", "ctrl"],
             {"r.yaml": r, "ctrl/kin.yaml": edit(fn)}, stderr=stderr)
    case("controller-missing-file", fam, "missing fields",
         ["validate", "r.yaml", "--controllers", "ctrl"], {"r.yaml": r, "ctrl/dyn.yaml": kin_yaml},
         stderr=r"kin\.yaml")


def _resealed_without_entry(c):
    """recipe_entry removed and the seal recomputed: what the seal cannot see, validate's
    recipe-entry check still refuses."""
    c.pop("recipe_entry")
    seal(c)


def _gain_and_margin(c):
    """K2's first gain lowered from 2 to 1.5 and its certificate margin with it (the margin of
    a positive diagonal gain is its smallest entry)."""
    c["K2"][0] = 1.5
    c["certificate"]["checks"]["K2_positive_definite"]["margin"] = 1.5


def tampered_controller_cases(kin_yaml: str, recipe: str, edit):
    """Controllers edited after synthesis (issue 20): refused by validate and by export. The case
    folder holds the model file the controller names (``model_source.path`` ../model.yaml), the
    shared one byte for byte unless the case edits it."""
    fam = "controller yaml"
    model = (CORPUS / "_shared" / "model.yaml").read_text()
    edited_model = model.replace("p9: 0.97", "p9: 0.9")
    params = lambda **kw: lambda c: c["model"]["params"].update(kw)     # noqa: E731
    check = lambda name, **kw: lambda c: c["certificate"]["checks"][name].update(kw)  # noqa: E731
    cases = [
        ("negative-inertia", "physical bounds", params(p1=-0.155), model,
         r"kin\.yaml: model: params\.p1 should be positive"),
        ("negative-drag", "physical bounds", params(p13=-0.971), model,
         r"kin\.yaml: model: params\.p13 should be non-negative"),
        ("p9-1e308", "physical bounds", params(p9=1e308), model,
         r"kin\.yaml: model: params\.p9 should be at most 10000"),
        ("model-file-edited", "tampered artifacts", lambda c: None, edited_model,
         r"kin\.yaml: was synthesized on a model file of another content than .*model\.yaml"),
        ("sha-edited", "tampered artifacts",
         lambda c: c["model_source"].update(sha256="f" * 64), model,
         r"kin\.yaml: was synthesized on a model file of another content"),
        ("embedded-model-edited", "tampered artifacts", params(p11=0.5), model,
         r"kin\.yaml: model is not the model of .*model\.yaml it names"),
        ("source-etc-passwd", "names and paths",
         lambda c: c["model_source"].update(path="/etc/passwd"), model,
         r"kin\.yaml: model_source\.path should name the model \.yaml"),
        ("source-dotdot-hosts", "names and paths",
         lambda c: c["model_source"].update(path="../../../../../../etc/hosts"), model,
         r"kin\.yaml: model_source\.path should name the model \.yaml"),
        ("source-sha-short", "tampered artifacts",
         lambda c: c["model_source"].update(sha256="abc"), model,
         r"kin\.yaml: model_source\.sha256 should be a sha256"),
        ("certificate-flipped", "tampered artifacts",
         lambda c: c["certificate"].update(passed=False), model,
         r"kin\.yaml: certificate\.passed is false but its checks give true"),
        ("check-negative-margin", "tampered artifacts",
         check("K1_positive_definite", margin=-1.0), model,
         r"kin\.yaml: certificate\.checks\.K1_positive_definite\.passed is true but its margin"),
        ("gain-edited-margin-kept", "tampered artifacts", lambda c: c.update(K2=[0.5, 2, 2, 10]),
         model, r"kin\.yaml: certificate\.checks\.K2_positive_definite\.margin is 2\.0 but"),
        ("check-removed", "tampered artifacts",
         lambda c: c["certificate"]["checks"].pop("K1_positive_definite"), model,
         r"kin\.yaml: certificate\.checks\.K1_positive_definite is missing"),
        ("gain-400-digits", "numeric ranges", lambda c: c.update(K1=[int("9" * 400), 1, 1, 1]),
         model, r"kin\.yaml: K1\[0\] should be a finite number but is an integer of about 400"),
        ("gain-negative", "numeric ranges", lambda c: c.update(K1=[1, -1, 1, 1]), model,
         r"kin\.yaml: K1 should be positive"),
    ]
    for id_, cls, fn, model_text, stderr in cases:
        case(f"controller-{id_}", fam, cls, ["validate", "r.yaml", "--controllers", "ctrl"],
             {"r.yaml": recipe, "ctrl/kin.yaml": edit(fn), "model.yaml": model_text},
             stderr=stderr)
        case(f"export-{id_}", fam, cls, ["export", "ctrl/kin.yaml", "--out", "o"],
             {"ctrl/kin.yaml": edit(fn), "model.yaml": model_text}, stderr=stderr)


def file_kind_cases():
    fam = "file kinds"
    case("log-is-directory", fam, "file kinds", ["identify", "r.yaml"],
         {"r.yaml": identify_recipe(log="logdir.csv"), "logdir.csv/keep": "x\n"},
         stderr=r"logdir\.csv: is a folder, not a log file")
    case("log-is-dev-null", fam, "file kinds", ["identify", "r.yaml"],
         {"r.yaml": identify_recipe(log="/dev/null")}, stderr=r"/dev/null.*regular file")
    case("log-is-fifo", fam, "file kinds", ["identify", "r.yaml"],
         {"r.yaml": identify_recipe(log="log.csv")}, setup={"fifo": "log.csv"},
         stderr=r"log\.csv.*regular file")
    case("log-option-fifo", fam, "file kinds", ["identify", "r.yaml", "--log", "x.csv"],
         {"r.yaml": identify_recipe()}, setup={"fifo": "x.csv"}, stderr=r"x\.csv.*regular file")
    case("recipe-is-fifo", fam, "file kinds", ["check", "r.yaml"], {}, setup={"fifo": "r.yaml"},
         stderr=r"r\.yaml.*regular file")
    case("recipe-is-directory", fam, "file kinds", ["run", "r.yaml"], {"r.yaml/keep": "x\n"},
         stderr=r"r\.yaml.*(regular file|folder|directory)")
    case("recipe-is-dev-null", fam, "file kinds", ["synthesize", "/dev/null"], {},
         stderr=r"/dev/null.*regular file")
    case("recipe-missing", fam, "file kinds", ["validate", "nothere.yaml"], {},
         stderr=r"nothere\.yaml")
    case("refcsv-is-fifo", fam, "file kinds", ["validate", "r.yaml"],
         {"r.yaml": velocity_recipe(validate=validate_section(
             reference="{type: csv, path: ref.csv}"))}, setup={"fifo": "ref.csv"},
         stderr=r"ref\.csv.*regular file")


def yaml_and_name_cases():
    """Issue 20, items 8 and 9: YAML as people write it (merge keys taken; the YAML 1.1 number
    forms nobody means refused, saying how they were read) and names that map one-to-one to
    files (names with the old separator '__' flown, duplicated names refused)."""
    fam = "recipe"
    dyn = ("{name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1], "
           "K4: [1, 1, 1, 1]}")
    base = velocity_recipe([KIN, dyn], validate=validate_section(controllers="[kin, dyn]"))
    # -- YAML 1.1 numbers: every spelling in several places
    spellings = {"sexagesimal-1-30": ("1:30", "base-60"), "sexagesimal-neg": ("-1:30", "base-60"),
                 "sexagesimal-hms": ("1:00:00", "base-60"),
                 "sexagesimal-float": ("2:05.5", "base-60"), "octal-010": ("010", "octal"),
                 "octal-neg": ("-010", "octal"), "octal-007": ("007", "octal"),
                 "octal-underscore": ("0_10", "octal")}
    places = {"duration": ("duration_s: 2", "duration_s: {}"),
              "gain": ("K1: [1, 1, 1, 1]", "K1: [1, {}, 1, 1]"),
              "dt": ("dt: 0.01", "dt: {}")}
    for sid, (value, kind) in spellings.items():
        for pid, (old, new) in places.items():
            case(f"yaml11-{sid}-{pid}", fam, "YAML 1.1 numbers", ["check", "r.yaml"],
                 {"r.yaml": base.replace(old, new.format(value), 1)},
                 stderr=rf"r\.yaml: line \d+: {re.escape(value)} is read by YAML 1\.1 as the "
                        rf"{kind} number")
    case("yaml11-octal-name", fam, "YAML 1.1 numbers", ["check", "r.yaml"],
         {"r.yaml": base.replace("name: c", "name: 0100", 1)},
         stderr=r"r\.yaml: line 1: 0100 is read by YAML 1\.1 as the octal number 64")
    for sid, text in (("quoted", base.replace("duration_s: 2", "duration_s: '1:30'")),
                      ("hex", base.replace("K1: [1, 1, 1, 1]", "K1: [0x1, 1, 1, 1]")),
                      ("underscore", base.replace("duration_s: 2", "duration_s: 1_0")),
                      ("zero", base.replace("K1: [1, 1, 1, 1]", "K1: [1, 1, 1, 0.5]"))):
        exit_ = 2 if sid == "quoted" else 0
        case(f"yaml11-not-refused-{sid}", fam, "YAML 1.1 numbers (accepted)",
             ["check", "r.yaml"], {"r.yaml": text}, exit=exit_,
             stderr=r"duration_s should be a number but is '1:30'" if exit_ else None)
    # -- merge keys: the ways people keep a recipe short, all loaded
    kin_anchor = "{name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}"
    merged = {
        "controller": velocity_recipe(
            [f"&kin {kin_anchor}", "{<<: *kin, name: kin2, K2: [4, 4, 4, 10]}"],
            validate=validate_section(controllers="[kin, kin2]")),
        "scenario": velocity_recipe(validate=validate_section().replace(
            "    - name: s\n", "    - &s\n      name: s\n") + "    - {<<: *s, name: s2}\n"),
        "list": None,
        "nested": None,
        "block": velocity_recipe(
            ["&kin\n      name: kin\n      type: kinematic\n      K1: [1, 1, 1, 1]\n"
             "      K2: [2, 2, 2, 10]",
             "<<: *kin\n      name: kin2"],
            validate=validate_section(controllers="[kin, kin2]")),
    }
    merged["list"] = velocity_recipe(
        [f"&kin {kin_anchor}", "&k1 {<<: *kin, name: k1, K1: [2, 2, 2, 2]}",
         "{<<: [*k1, *kin], name: k2}"],
        validate=validate_section(controllers="[kin, k1, k2]"))
    merged["nested"] = velocity_recipe(
        [f"&kin {kin_anchor}", "&k1 {<<: *kin, name: k1}", "{<<: *k1, name: k2, K2: [1, 1, 1, 1]}"],
        validate=validate_section(controllers="[k2]"))
    for mid, text in merged.items():
        case(f"merge-keys-{mid}", fam, "YAML merge keys (accepted)", ["check", "r.yaml"],
             {"r.yaml": text}, exit=0, stderr=None)
    case("merge-keys-run", fam, "YAML merge keys (accepted)", ["run", "r.yaml", "--out", "out"],
         {"r.yaml": merged["controller"]}, exit=0, stderr=None)
    for mid, (text, stderr) in {
        "duplicate-own-key": (merged["controller"].replace("name: kin2,", "name: kin2, K2: 1,"),
                              r"duplicate key 'K2'"),
        "two-merge-keys": (merged["controller"].replace("{<<: *kin,", "{<<: *kin, <<: *kin,"),
                           r"duplicate key '<<'"),
        "merge-a-scalar": (merged["controller"].replace("{<<: *kin,", "{<<: 3,"),
                           r"not valid YAML.*mapping or list of mappings for merging"),
        "merge-unknown-alias": (merged["controller"].replace("*kin", "*nope"),
                                r"not valid YAML.*undefined alias"),
    }.items():
        case(f"merge-keys-{mid}", fam, "YAML merge keys misused", ["check", "r.yaml"],
             {"r.yaml": text}, stderr=rf"r\.yaml.*{stderr}")
    # -- duplicated names, in every list of names
    for i, ctrls in enumerate(("[kin, kin]", "[kin, kin, dyn]", "[kin, dyn, kin]",
                               "[dyn, kin, dyn]")):
        first = ctrls.strip("[]").split(", ")
        dup = next(j for j, c in enumerate(first) if c in first[:j])
        case(f"duplicate-scenario-controller-{i}", fam, "duplicate names", ["check", "r.yaml"],
             {"r.yaml": base.replace("controllers: [kin, dyn]", f"controllers: {ctrls}")},
             stderr=rf"scenarios\[0\]\.controllers\[{dup}\]: '{first[dup]}' is listed twice")
    for i, other in enumerate(("kin", "Kin", "KIN")):
        case(f"duplicate-controller-name-{i}", fam, "duplicate names", ["check", "r.yaml"],
             {"r.yaml": velocity_recipe([KIN, KIN.replace("name: kin", f"name: {other}")])},
             stderr=rf"synthesize\.controllers\[1\]\.name: controller name '{other}' is used "
                    r"twice")
    for i, other in enumerate(("s", "S")):
        second = validate_section().split("scenarios:\n")[1].replace("- name: s\n",
                                                                      f"- name: {other}\n")
        case(f"duplicate-scenario-name-{i}", fam, "duplicate names", ["check", "r.yaml"],
             {"r.yaml": velocity_recipe(validate=validate_section() + second)},
             stderr=rf"scenarios\[1\]\.name: scenario name '{other}' is used twice")
    for i, (logs, extra, key) in enumerate((
            ("../_shared/flight.csv, ../_shared/flight.csv", "", r"identify\.logs\[1\]"),
            ("../_shared/flight.csv, ./../_shared/flight.csv", "", r"identify\.logs\[1\]"),
            ("../_shared/flight.csv, {path: ../_shared/flight.csv}", "", r"identify\.logs\[1\]"),
            ("../_shared/flight.csv", "  validation_logs: [../_shared/../_shared/flight.csv]\n",
             r"identify\.validation_logs\[0\]"))):
        case(f"duplicate-log-{i}", fam, "duplicate names", ["identify", "r.yaml"],
             {"r.yaml": identify_recipe(log=logs, extra=extra)},
             stderr=rf"{key}: .*flight\.csv is the log of identify\.logs\[0\] again")
    # -- names holding the old trace separator: every pair flown, one trace each
    for i, (c1, c2, s1, s2) in enumerate((("kin", "x__kin", "s__x", "s"),
                                          ("a_", "_b", "s", "s_"))):
        ctrls = [KIN.replace("name: kin", f"name: {c1}"), KIN.replace("name: kin", f"name: {c2}")]
        val = (validate_section(duration=0.5, controllers=f"[{c1}]").replace("name: s\n",
                                                                              f"name: {s1}\n")
               + validate_section(duration=0.5, controllers=f"[{c2}]").split("scenarios:\n")[1]
               .replace("name: s\n", f"name: {s2}\n"))
        case(f"trace-names-separator-{i}", fam, "names with '__' (accepted)",
             ["run", "r.yaml", "--out", "out"], {"r.yaml": velocity_recipe(ctrls, validate=val)},
             exit=0, stderr=None)


def out_cases():
    fam = "cli/out"
    syn = velocity_recipe()
    ident = identify_recipe()
    for cmd, text in (("identify", ident), ("synthesize", syn), ("validate", syn),
                      ("run", syn)):
        extra = ["--controllers", "../_shared/ctrl"] if cmd == "validate" else []
        case(f"out-user-file-{cmd}", fam, "user file in --out", [cmd, "r.yaml", *extra, "--out",
                                                                  "keep"],
             {"r.yaml": text}, setup={"user_file": "keep/notes.txt"},
             stderr=r"keep.*did not write.*notes\.txt")
        case(f"out-is-file-{cmd}", fam, "--out is a file", [cmd, "r.yaml", *extra, "--out", "f"],
             {"r.yaml": text}, setup={"user_file": "f"}, stderr=r"\bf: exists and is not a folder")
    case("out-user-file-run-force", fam, "user file in --out",
         ["run", "r.yaml", "--out", "keep", "--force"], {"r.yaml": syn},
         setup={"user_file": "keep/synthesize/notes.txt"}, stderr=r"keep.*did not write")
    case("out-user-file-in-run-stage", fam, "user file in --out",
         ["run", "r.yaml", "--out", "keep", "--force"],
         {"r.yaml": syn, "keep/manifest.json": RUN_MANIFEST},
         setup={"user_file": "keep/synthesize/notes.txt"},
         stderr=r"keep/synthesize.*did not write.*notes\.txt")
    case("out-under-file", fam, "--out under a file",
         ["synthesize", "r.yaml", "--out", "f/sub"], {"r.yaml": syn},
         setup={"user_file": "f"}, stderr=r"f/sub: f is not a folder")
    case("out-dot", fam, "--out '.'", ["synthesize", "r.yaml", "--out", "."], {"r.yaml": syn},
         stderr=r"did not write")
    case("out-dot-run", fam, "--out '.'", ["run", "r.yaml", "--out", "."], {"r.yaml": syn},
         stderr=r"did not write")
    case("out-empty", fam, "--out ''", ["synthesize", "r.yaml", "--out", ""], {"r.yaml": syn},
         stderr=r"--out")
    case("out-empty-identify", fam, "--out ''", ["identify", "r.yaml", "--out", ""],
         {"r.yaml": ident}, stderr=r"--out")
    case("out-unwritable", fam, "unwritable --out",
         ["synthesize", "r.yaml", "--out", "/proc/quadsyn-out"], {"r.yaml": syn},
         stderr=r"/proc/quadsyn-out.*cannot")
    case("out-dev-null-child", fam, "--out under a file",
         ["synthesize", "r.yaml", "--out", "/dev/null/x"], {"r.yaml": syn},
         stderr=r"/dev/null")
    case("out-too-long", fam, "unwritable --out",
         ["synthesize", "r.yaml", "--out", "o" * 300], {"r.yaml": syn}, stderr=r"ooo")
    case("export-user-file", fam, "user file in --out",
         ["export", "../_shared/ctrl/kin.yaml", "--out", "keep"], {},
         setup={"user_file": "keep/notes.txt"}, stderr=r"keep.*notes\.txt")
    case("export-out-file", fam, "--out is a file",
         ["export", "../_shared/ctrl/kin.yaml", "--out", "f"], {},
         setup={"user_file": "f"}, stderr=r"\bf\b.*not a folder")
    case("export-controller-with-format", fam, "field types",
         ["export", "../_shared/ctrl/kin.yaml", "--format", "json", "--out", "o"], {},
         stderr=r"kin\.yaml: is a controller \(type 'kinematic'\); --format writes a model")
    case("export-controller-dev-null", fam, "file kinds",
         ["export", "/dev/null", "--out", "o"], {}, stderr=r"/dev/null: is not a regular file")


# ------------------------------------------------ files and folders of the user's (issue 20)

DEAD_PID = "4194303"          # pid_max - 1 on 64-bit Linux: no process in a test run has it
RUN_MANIFEST = '{"quadsyn_run": 1, "stages": {}}\n'
STAMP_EMPTY = '{"tool": "quadsyn", "files": []}'
SHA0 = "0" * 64
# what a user may keep under the name manifest.json: none of it is quadsyn's marker
FOREIGN_MANIFESTS = {
    "text": "my notes about this flight\n",
    "empty": "",
    "empty-object": "{}\n",
    "list": "[1, 2, 3]\n",
    "stages-only": '{"stages": {}}\n',
    "format-key": '{"format": 1, "stages": {"identify": {}}}\n',
    "marker-string": '{"quadsyn_run": "1", "stages": {}}\n',
    "marker-zero": '{"quadsyn_run": 0, "stages": {}}\n',
    "marker-float": '{"quadsyn_run": 1.0, "stages": {}}\n',
    "stage-keys": '{"identify": "done", "validate": {"by": "me"}}\n',
    "earlier-layout-no-folder": json.dumps({"synthesize": {"inputs": SHA0, "outputs": {}}}),
    "npm": '{"name": "flight-tools", "version": "1.0.0", "dependencies": {}}\n',
    "latin1": "caf\u00e9 \u00fe\u00ff\n",
}
# a user's file given (or defaulted) as report's side-by-side page
REPORT_FILES = {
    "thesis.tex": "\\documentclass{article}\n\\begin{document}my thesis\\end{document}\n",
    "report-compare.html": "<!doctype html><html><head><title>mine</title></head><body>"
                           "my comparison</body></html>\n",
    "results.html": "<html><head></head><body>quadsyn report \u2014 runs side by side</body>"
                    "</html>\n",
    "validate-page.html": "<!doctype html><html><head><meta charset='utf-8'><meta "
                          "name='generator' content='quadsyn validate page, format 1'></head>"
                          "<body></body></html>\n",
    "marker-in-body.html": "<html><head></head><body><meta name='generator' content='quadsyn "
                           "compare page, format 1'></body></html>\n",
    "notes.md": "# notes\n",
    "empty.html": "",
}
# a user's folder beside the stage folders, named as quadsyn's staging or replaced folders were
BACKUP_FOLDERS = {
    "synthesize-old": (".synthesize.old", {}),
    "validate-old": (".validate.old", {}),
    "synthesize-random": (".synthesize.k2v9x1", {}),
    "bare-pid-mark": (".synthesize.u1s2r3", {".quadsyn-staging": DEAD_PID + "\n"}),
    "copied-mark": (".validate.c0p1ed", {".quadsyn-staging": json.dumps(
        {"tool": "quadsyn", "pid": int(DEAD_PID), "nonce": ".validate.other"})}),
    "stamped-old": (".synthesize.old", {".quadsyn-stage": STAMP_EMPTY}),
}


def ownership_cases():
    """Issue 20, items 1 and 10: a user's manifest.json, report page and backup-like folder are
    never replaced or deleted, and a second writer is refused naming the first."""
    fam = "cli/out"
    syn = velocity_recipe()
    for name, text in FOREIGN_MANIFESTS.items():
        for force in ([], ["--force"]) if name in ("empty-object", "stages-only") else ([],):
            case(f"manifest-foreign-{name}{'-force' if force else ''}", fam,
                 "foreign manifest.json in run --out", ["run", "r.yaml", "--out", "keep", *force],
                 {"r.yaml": syn}, setup={"user_files": {"keep/manifest.json": text}},
                 stderr=r"keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run "
                        r"should be).*choose another --out")
    case("manifest-newer-format", fam, "foreign manifest.json in run --out",
         ["run", "r.yaml", "--out", "keep"], {"r.yaml": syn},
         setup={"user_files": {"keep/manifest.json": '{"quadsyn_run": 7, "stages": {}}\n'}},
         stderr=r"keep/manifest\.json: quadsyn_run is 7 but this quadsyn writes run folders "
                r"of format 1")
    case("manifest-is-folder", fam, "foreign manifest.json in run --out",
         ["run", "r.yaml", "--out", "keep"], {"r.yaml": syn},
         setup={"user_files": {"keep/manifest.json/notes.txt": USER_NOTE}},
         stderr=r"keep/manifest\.json: is not a regular file")
    for name, text in REPORT_FILES.items():
        out = [] if name == "report-compare.html" else ["--out", name]
        case(f"report-out-user-{name.replace('.', '-')}", fam, "user file as report --out",
             ["report", "a", "b", *out], {}, setup={"runs": ["a", "b"],
                                                    "user_files": {name: text}},
             stderr=rf"{re.escape(name)}: exists and is not a compare page quadsyn wrote")
    case("report-out-own-page", fam, "user file as report --out",
         ["report", "a", "b", "--out", "cmp.html"],
         {"cmp.html": "<!doctype html><html><head><meta charset='utf-8'><meta name='generator' "
                      "content='quadsyn compare page, format 1'></head><body></body></html>\n"},
         setup={"runs": ["a", "b"]}, exit=0, stderr=None,
         note="quadsyn's own earlier side-by-side page (its marker) is replaced")
    run_folder = {"keep/manifest.json": RUN_MANIFEST, "keep/synthesize/.quadsyn-stage":
                  STAMP_EMPTY, "keep/validate/.quadsyn-stage": STAMP_EMPTY}
    for name, (folder, extra) in BACKUP_FOLDERS.items():
        files = {"r.yaml": syn, **run_folder,
                 **{f"keep/{folder}/{k}": v for k, v in extra.items()}}
        case(f"run-force-keeps-{name}", fam, "user folder named like quadsyn's backup",
             ["run", "r.yaml", "--out", "keep", "--force"], files,
             setup={"user_files": {f"keep/{folder}/notes.txt": USER_NOTE}}, exit=0,
             stderr=None, note="the run succeeds and the user's folder stays as it was")
    writers = {
        "run": (["run", "r.yaml", "--out", "keep"], "keep"),
        "run-force": (["run", "r.yaml", "--out", "keep", "--force"], "keep"),
        "synthesize": (["synthesize", "r.yaml", "--out", "keep/synthesize"], "keep"),
        "validate": (["validate", "r.yaml", "--controllers", "../_shared/ctrl", "--out",
                      "keep/validate"], "keep"),
        "validate-default": (["validate", "r.yaml", "--controllers", "../_shared/ctrl"],
                             "runs/c"),
        "identify": (["identify", "i.yaml", "--out", "keep/identify"], "keep"),
        "export": (["export", "../_shared/ctrl/kin.yaml", "--out", "keep/c"], "keep"),
        "report": (["report", "a", "b", "--out", "keep/cmp.html"], "keep"),
    }
    for name, (cmd, locked) in writers.items():
        case(f"second-writer-{name}", fam, "second writer on one folder", cmd,
             {"r.yaml": syn, "i.yaml": identify_recipe()},
             setup={"lock": [locked], **({"runs": ["a", "b"]} if name == "report" else {})},
             stderr=rf"{re.escape(locked)}: is being written by quadsyn \(pid \d+\); wait for "
                    r"it or choose another --out")


USER_NOTE = "the user's notes: quadsyn must never remove them\n"


def synthesized_kin(shared: Path) -> str:
    """Synthesize the shared kinematic controller once (through the CLI) and return its YAML."""
    from typer.testing import CliRunner

    from quadsyn.cli import app
    (shared / "r.yaml").write_text(velocity_recipe(model="model.yaml"))
    here = os.getcwd()
    os.chdir(shared)                      # relative paths: the artifacts name no scratch folder
    try:
        res = CliRunner().invoke(app, ["-q", "synthesize", "r.yaml", "--out", "ctrl"])
    finally:
        os.chdir(here)
    assert res.exit_code == 0, res.output
    (shared / "r.yaml").unlink()
    return (shared / "ctrl" / "kin.yaml").read_text()


def unit_cases(d):
    """Issue 20, item 4: velocities and commands in the wrong unit, a log given twice."""
    fam = "csv"
    t, eta, mu, mu_ref = d["t"], d["eta"], d["mu"], d["mu_ref"]
    lin = lambda f: np.array([f, f, f, 1.0])  # noqa: E731
    for f, guess, code in ((2.0, r"x2\?", 0), (0.5, r"x0\.5\?", 0),
                           (1.6, r"(scaled by 1\.\d+|x2)\?", 0),
                           (3.6, r"in km/h \(x3\.6\)\?", 2), (10.0, r"x10\?", 2),
                           (1000.0, r"in mm/s", 2), (-1.0, r"opposite sign", 2)):
        case(f"csv-velocities-x{f:g}", fam, "unit mistakes", ["identify", "r.yaml", "--out", "out"],
             {"r.yaml": identify_recipe(log="log.csv"),
              "log.csv": csv_text(t, eta, mu * lin(f), mu_ref)}, exit=code,
             stderr=rf"u_l: the logged velocity is .*{guess}")
    yaw = mu.copy()
    yaw[:, 3] = np.rad2deg(yaw[:, 3])
    case("csv-yaw-rate-degrees", fam, "unit mistakes", ["identify", "r.yaml", "--out", "out"],
         {"r.yaml": identify_recipe(log="log.csv"), "log.csv": csv_text(t, eta, yaw, mu_ref)},
         stderr=r"omega: .*are the yaw rates in degrees")
    for f in (10, 100):
        case(f"csv-commands-x{f}", fam, "unit mistakes", ["identify", "r.yaml", "--out", "out"],
             {"r.yaml": identify_recipe(log="log.csv"),
              "log.csv": csv_text(t, eta, mu, mu_ref * f)}, exit=0,
             stderr=rf"u_l's static gain 1/C is .*are the commands x{f}\?")
    text = csv_text(t, eta, mu, mu_ref)
    case("csv-same-log-twice", fam, "unit mistakes", ["identify", "r.yaml", "--out", "out"],
         {"r.yaml": identify_recipe(log="log.csv, copy.csv"), "log.csv": text, "copy.csv": text},
         stderr=r"identify\.logs\[1\] \(.*copy\.csv\) holds the same log as identify\.logs\[0\]")
    case("csv-validation-is-training", fam, "unit mistakes",
         ["identify", "r.yaml", "--out", "out"],
         {"r.yaml": identify_recipe(log="log.csv", extra="  validation_logs: [v.csv]\n"),
          "log.csv": text, "v.csv": text},
         stderr=r"identify\.validation_logs\[0\] .* holds the same log as identify\.logs\[0\]")
    # oversized and garbage logs: only their first bytes are committed, the rest is a sparse
    # hole the test makes (setup sparse: name -> size)
    header = "t,x,y,z,psi,u_l,u_m,u_n,omega,u_l_ref,u_m_ref,u_n_ref,omega_ref\n"
    for id_, name, head, size, stderr in (
            ("log-sparse-2gb-csv", "log.csv", header, 2 ** 31, r"2,048 MB, more than the 512 MB"),
            ("log-sparse-600mb-mat", "log.mat", "MATLAB 5.0 MAT-file", 600 * 2 ** 20,
             r"600 MB, more than the 512 MB"),
            ("log-sparse-1tb-ulg", "log.ulg", "ULog", 2 ** 40, r"1,048,576 MB, more than"),
            ("log-header-then-nul", "log.csv", header, 511 * 2 ** 20, r"holds NUL bytes"),
            ("log-nul-mat", "log.mat", "", 300 * 2 ** 20, r"starts with 4096 NUL bytes"),
            ("log-nul-ulg", "log.ulg", "", 300 * 2 ** 20, r"starts with 4096 NUL bytes")):
        case(id_, fam if name.endswith(".csv") else name.rsplit(".", 1)[1].replace("ulg", "ulog"),
             "oversized and garbage logs", ["identify", "r.yaml", "--out", "out"],
             {"r.yaml": identify_recipe(log=name), name: head.encode()},
             setup={"sparse": {name: size}}, stderr=stderr,
             note="the file is extended to its size at test time (a sparse hole)")
    case("csv-control-bytes", fam, "oversized and garbage logs",
         ["identify", "r.yaml", "--out", "out"],
         {"r.yaml": identify_recipe(log="log.csv"),
          "log.csv": header.encode() + bytes(range(1, 9)) * 2000},
         stderr=r"control characters: not a text CSV")


def bound_cases():
    """Issue 20, item 5: work beyond the stated bounds is refused at load, naming the key."""
    fam = "recipe"
    many = lambda n: "[" + ", ".join(f"k{i}" for i in range(n)) + "]"  # noqa: E731
    kins = lambda n: [KIN.replace("name: kin", f"name: k{i}") for i in range(n)]  # noqa: E731
    for runs in ("1e21", "100000", "1000000000000000000000"):
        case(f"sweep-runs-{runs[:8]}", fam, "unbounded work", ["check", "r.yaml"],
             {"r.yaml": velocity_recipe() + f"  sweep: {{runs: {runs}}}\n"},
             stderr=r"validate\.sweep\.runs should be (at most 10000|an integer)")
    for runs in ("1000000000", "10001"):
        for cmd in ("validate", "run"):
            case(f"cli-runs-{runs}-{cmd}", fam, "unbounded work",
                 [cmd, "r.yaml", "--runs", runs, "--out", "out"], {"r.yaml": velocity_recipe()},
                 stderr=r"--runs should be at most 10,000")
    case("scenario-51-controllers", fam, "unbounded work", ["check", "r.yaml"],
         {"r.yaml": velocity_recipe(kins(51), validate_section(controllers=many(51)))},
         stderr=r"scenarios\[0\]\.controllers has 51 names, more than 50")
    case("recipe-101-controllers", fam, "unbounded work", ["check", "r.yaml"],
         {"r.yaml": velocity_recipe(kins(101), validate_section(controllers="[k0]"))},
         stderr=r"synthesize\.controllers has 101 entries, more than the 100")
    scen = validate_section()
    body = scen.split("    - name: s\n", 1)[1]
    text = velocity_recipe(validate="validate:\n  dt: 0.01\n  scenarios:\n" + "".join(
        f"    - name: s{i}\n" + body for i in range(101)))
    case("recipe-101-scenarios", fam, "unbounded work", ["check", "r.yaml"], {"r.yaml": text},
         stderr=r"validate\.scenarios has 101 scenarios, more than the 100")
    text = velocity_recipe(kins(50), "validate:\n  dt: 0.01\n  sweep: {runs: 1000}\n"
                           "  scenarios:\n" + "".join(
                               f"    - name: s{i}\n" + body.replace("[kin]", many(50))
                               for i in range(3)))
    case("sweep-150000-flights", fam, "unbounded work", ["check", "r.yaml"], {"r.yaml": text},
         stderr=r"150,000 flights, more than the 100,000")


def cluster_cases():
    """Issue 21, item 1: a --scheduler that is no address, or a --connect-timeout that is no
    duration, is refused at once, naming it, before any flight."""
    fam = "recipe"
    sweep = ["validate", "r.yaml", "--controllers", "../_shared/ctrl", "--runs", "2", "--out",
             "out", "--backend", "dask"]
    for id_, address, message in (
            ("scheduler-no-port", "tcp://127.0.0.1:port", r"is not a Dask scheduler address"),
            ("scheduler-http", "http://127.0.0.1:8786", r"unknown address scheme 'http'"),
            ("scheduler-port-70000", "tcp://127.0.0.1:70000", r"port 70000 is out of range")):
        case(id_, fam, "bad cluster address", [*sweep, "--scheduler", address],
             {"r.yaml": velocity_recipe()}, stderr=r"^error: --scheduler .*" + message)
    for value in ("nan", "-1"):
        case(f"connect-timeout-{value}", fam, "bad cluster address",
             [*sweep, "--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", value],
             {"r.yaml": velocity_recipe()}, stderr=r"--connect-timeout should be seconds")


def main(target: Path | None = None):
    global CORPUS
    CORPUS = Path(target) if target is not None else HERE / "corpus"
    CASES.clear()
    if CORPUS.exists():
        shutil.rmtree(CORPUS)
    CORPUS.mkdir(parents=True)
    d = flight()
    shared = write_shared(d)
    kin = synthesized_kin(shared)
    recipe_cases()
    range_cases()
    csv_cases(d)
    mat_cases(d)
    ulog_cases(d)
    inspect_cases(d)
    model_cases()
    controller_cases(kin)
    file_kind_cases()
    yaml_and_name_cases()
    out_cases()
    unit_cases(d)
    bound_cases()
    cluster_cases()
    ownership_cases()
    header = ("# The hostile-input corpus (issue 14), written by tests/hostile/make_corpus.py and\n"
              "# replayed by tests/hostile/test_corpus.py. Each case runs `quadsyn <command>` in\n"
              "# its folder; exit is the expected code, stderr a regex the one stderr line must\n"
              "# match (null: no check); setup lists what the test makes before running.\n")
    (CORPUS / "cases.yaml").write_text(header + yaml.safe_dump(CASES, sort_keys=False,
                                                               width=100))
    size = sum(p.stat().st_size for p in CORPUS.rglob("*") if p.is_file())
    print(f"wrote {len(CASES)} cases, {size / 1024:.0f} KB in {CORPUS}")


if __name__ == "__main__":
    main()
