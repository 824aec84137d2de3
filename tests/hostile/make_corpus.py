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

import os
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
        csv_text(t, eta, mu * 10, mu_ref), r"differentiated positions")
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
    case("controller-missing-file", fam, "missing fields",
         ["validate", "r.yaml", "--controllers", "ctrl"], {"r.yaml": r, "ctrl/dyn.yaml": kin_yaml},
         stderr=r"kin\.yaml")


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
         {"r.yaml": syn, "keep/manifest.json": '{"stages": {}}\n'},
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
    case("export-controller-dev-null", fam, "file kinds",
         ["export", "/dev/null", "--out", "o"], {}, stderr=r"/dev/null: is not a regular file")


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
    model_cases()
    controller_cases(kin)
    file_kind_cases()
    out_cases()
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
