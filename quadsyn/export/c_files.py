"""The C files every exported controller shares: CasADi code generation, Makefile, harness.

The harness is one program for every controller: it reads the recorded step inputs from stdin
(one step per line, ``<P>_N_IN`` numbers as the header lays them out), runs the controller's
step on them in order from its initial state and prints the ``<P>_N_OUT`` outputs of every step
with 17 significant digits; it then runs the whole record again ``passes`` times and reports the
mean step time of the fastest pass on stderr.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import casadi as ca

from .._vendor import DAQP_C as DAQP_DIR

DAQP_VERSION = "0.11.0"
# the flags the daqp 0.11.0 wheel compiles DAQP with (its setup.py, less -DPROFILING, which only
# times the solve): the exported solve takes the floating-point path of the Python one
DAQP_CFLAGS = "-O3 -std=c99 -fassociative-math -fno-signed-zeros -fno-trapping-math"


def c_prefix(name: str) -> str:
    """A C identifier prefix from a controller name (names hold letters, digits, _ . -)."""
    return "qs_" + re.sub(r"[^A-Za-z0-9_]", "_", name).lower()


def generate(fn: ca.Function, name: str, folder: Path) -> dict:
    """Write ``name.c`` and ``name.h`` (CasADi code generation) of ``fn`` renamed ``name``;
    return its work sizes."""
    ins = [fn.sx_in(i) for i in range(fn.n_in())] if fn.is_a("SXFunction") else \
        [fn.mx_in(i) for i in range(fn.n_in())]
    named = ca.Function(name, ins, fn.call(ins), fn.name_in(), fn.name_out())
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": True})
    cg.add(named)
    cg.generate(str(folder) + "/")
    return {"arg": int(named.sz_arg()), "res": int(named.sz_res()),
            "iw": int(named.sz_iw()), "w": int(named.sz_w())}


def work_decl(fname: str, sizes: dict) -> str:
    """Local work arrays for one call of a generated function."""
    return (f"    const casadi_real *arg_{fname}[{sizes['arg']}];\n"
            f"    casadi_real *res_{fname}[{sizes['res']}];\n"
            f"    casadi_int iw_{fname}[{sizes['iw'] + 1}];\n"
            f"    casadi_real w_{fname}[{sizes['w'] + 1}];\n")


def copy_daqp(folder: Path) -> dict:
    """Copy the vendored DAQP C sources (with their licence) into ``folder/daqp``."""
    dst = Path(folder) / "daqp"
    for sub in ("src", "include"):
        (dst / sub).mkdir(parents=True)
        for f in sorted((DAQP_DIR / sub).glob("*.[ch]")):
            shutil.copyfile(f, dst / sub / f.name)
    for f in ("LICENSE", "README.md"):
        shutil.copyfile(DAQP_DIR / f, dst / f)
    return {"version": DAQP_VERSION, "licence": "MIT", "folder": "daqp",
            "sources": sorted(f.name for f in (DAQP_DIR / "src").glob("*.c")),
            "cflags": DAQP_CFLAGS}


def makefile(prefix: str, sources: list[str], daqp: bool = False) -> str:
    """The Makefile of an exported controller; with ``daqp`` it also compiles the DAQP
    sources in ``daqp/`` (with the daqp wheel's flags) into the library."""
    objs = " ".join(s.replace(".c", ".o") for s in sources)
    dq = ""
    if daqp:
        names = sorted(f.stem for f in (DAQP_DIR / "src").glob("*.c"))
        dq = ("DAQP_CFLAGS ?= " + DAQP_CFLAGS + "\n"
              "DAQP_OBJS = " + " ".join(f"daqp/src/{n}.o" for n in names) + "\n")
        objs += " $(DAQP_OBJS)"
    inc = " -Idaqp/include" if daqp else ""
    rules = ("daqp/src/%.o: daqp/src/%.c\n"
             "\t$(CC) $(DAQP_CFLAGS) -Idaqp/include -c $< -o $@\n\n") if daqp else ""
    return (f"# Builds lib{prefix}.a (the controller's step) and harness (reads recorded inputs).\n"
            "CC ?= cc\n"
            "CFLAGS ?= -O2 -std=c99 -Wall -Wno-unused-parameter -Wno-unused-variable\n"
            "LDLIBS = -lm\n" + dq + "\n"
            f"all: lib{prefix}.a harness\n\n"
            f"lib{prefix}.a: {objs}\n"
            "\tar rcs $@ $^\n\n" + rules +
            "%.o: %.c\n"
            f"\t$(CC) $(CFLAGS){inc} -c $< -o $@\n\n"
            f"harness: harness.c lib{prefix}.a\n"
            f"\t$(CC) $(CFLAGS){inc} -o $@ harness.c lib{prefix}.a $(LDLIBS)\n\n"
            "clean:\n"
            f"\trm -f *.o {'daqp/src/*.o ' if daqp else ''}lib{prefix}.a harness\n\n"
            ".PHONY: all clean\n")


def harness(prefix: str) -> str:
    P = prefix.upper()
    return f"""/* Replays recorded step inputs through {prefix}_step_flat (layout: see the header).
   usage: ./harness [passes] < inputs.txt > outputs.txt
   stdout: the outputs of every step of the first pass; stderr: the median and the 95th
   percentile of the time of one step over all steps of the timed passes. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "{prefix}.h"

static double now(void) {{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}}

static int cmp(const void *a, const void *b) {{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}}

static {prefix}_state s;

int main(int argc, char **argv) {{
    int passes = argc > 1 ? atoi(argv[1]) : 20, cap = 1024, n = 0, i, k, p;
    double *in = malloc(sizeof(double) * {P}_N_IN * cap), out[{P}_N_OUT], *dt;
    for (;;) {{
        if (n == cap) in = realloc(in, sizeof(double) * {P}_N_IN * (cap *= 2));
        for (i = 0; i < {P}_N_IN; i++)
            if (scanf("%lf", &in[(size_t)n * {P}_N_IN + i]) != 1) break;
        if (i < {P}_N_IN) break;
        n++;
    }}
    if ({prefix}_init(&s)) {{
        fprintf(stderr, "init failed\\n");
        return 1;
    }}
    for (k = 0; k < n; k++) {{
        if ({prefix}_step_flat(&s, in + (size_t)k * {P}_N_IN, out)) {{
            fprintf(stderr, "step %d failed\\n", k);
            return 1;
        }}
        for (i = 0; i < {P}_N_OUT; i++) printf(i ? " %.17g" : "%.17g", out[i]);
        printf("\\n");
    }}
    {prefix}_free(&s);
    dt = malloc(sizeof(double) * ((size_t)n * passes + 1));
    for (p = 0; p < passes && n > 0; p++) {{
        {prefix}_init(&s);
        for (k = 0; k < n; k++) {{
            double t0 = now();
            {prefix}_step_flat(&s, in + (size_t)k * {P}_N_IN, out);
            dt[(size_t)p * n + k] = now() - t0;
        }}
        {prefix}_free(&s);
    }}
    k = n * (passes > 0 ? passes : 0);
    qsort(dt, k, sizeof(double), cmp);
    fprintf(stderr, "harness: %d steps, step time median %.3f us, p95 %.3f us (%d passes)\\n",
            n, k ? dt[k / 2] * 1e6 : 0.0, k ? dt[(int)(0.95 * (k - 1))] * 1e6 : 0.0, passes);
    free(dt);
    free(in);
    return 0;
}}
"""


_NON_FINITE = re.compile(r"(?<![A-Za-z0-9_.])(?:nan|inf)(?![A-Za-z0-9_])|"
                         r"=\s*casadi_nan\b|[-+*/(,]\s*casadi_nan\b")


def non_finite_constants(folder: Path) -> list[str]:
    """The C files quadsyn wrote in ``folder`` (the vendored ``daqp/`` copy aside) that hold a
    non-finite constant: Python's ``nan``/``inf`` spelt into a literal, or CasADi's
    ``casadi_nan`` used as a value. An export holding one is refused, never written."""
    out = []
    for f in sorted(Path(folder).rglob("*.[ch]")):
        if "daqp" in f.relative_to(folder).parts:
            continue
        if _NON_FINITE.search(f.read_text(errors="replace")):
            out.append(f.name)
    return out
