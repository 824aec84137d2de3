"""What every export ships besides its step: the test harness, its recorded data, a C++ example
caller, the Makefile and a README.

The harness (``harness.c``, C99 and C++) replays ``test_inputs.txt`` (one step per line: the
step's inputs, as the header lays them out) through ``<p>_step`` from ``<p>_init`` and either
prints the outputs of every step (17 significant digits) or, given ``test_expected.txt`` (the
Python controller's outputs on the same steps), checks them: the real outputs to
``|c - e| <= tol (1 + |e|)``, the status outputs exactly. Built with ``-DQS_COUNT_ALLOC`` and
linked with GNU ld's ``--wrap`` for ``malloc``/``calloc``/``realloc``/``free`` it counts the heap
calls made inside ``init``, the steps and ``free`` and fails if a step made any. ``make test``
runs both and the example.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

TOLERANCE = 1e-6        # make test's default: |c - e| <= TOL (1 + |e|) on the real outputs


@dataclass(frozen=True)
class Layout:
    """One export's step as the harness and the example see it.

    ``inputs``: numbers per input line (the arrays the step takes, in order); ``n_real``,
    ``n_exact``, ``n_info``: the real outputs (compared to a tolerance), the status outputs
    (compared exactly) and the reported ones (counts, compared only by the tests) per output
    line; ``call``: C statements running one step on ``s`` from ``in`` into ``out`` (a double
    array) and setting ``int st`` (the step's return); ``example``: C++ statements filling the
    example's ``x``, ``ref`` (and ``u_prev``) for a step, and ``example_call``: the step call on
    them setting ``st``; ``columns``: the names of the output columns."""

    prefix: str
    inputs: int
    n_real: int
    n_exact: int
    n_info: int
    call: str
    example: str
    example_call: str
    columns: tuple

    @property
    def n_out(self) -> int:
        return self.n_real + self.n_exact + self.n_info


def harness(lay: Layout) -> str:
    """``harness.c``: see the module docstring."""
    p = lay.prefix
    return f"""/* Replays recorded step inputs through {p}_step (layout: {p}.h, README.md).
   usage: ./harness INPUTS [EXPECTED [TOL]] [--passes K]
   INPUTS: one step per line, {lay.inputs} numbers; without EXPECTED it prints the outputs of
   every step ({lay.n_out} numbers a line: {", ".join(lay.columns)}); with EXPECTED (the Python
   controller's outputs) it checks the first {lay.n_real} columns to |c - e| <= TOL (1 + |e|)
   (TOL default {TOLERANCE:g}) and the next {lay.n_exact} exactly, prints the result and exits 1
   on a difference. Built with -DQS_COUNT_ALLOC and -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,
   --wrap=free (GNU ld) it counts the heap calls inside init, the steps and free, and exits 1
   if a step made one. stderr: the median and 95th percentile of one step's time. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "{p}.h"

#define N_IN {lay.inputs}
#define N_OUT {lay.n_out}

#ifdef QS_COUNT_ALLOC
#ifdef __cplusplus
extern "C" {{
#endif
void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t k);
void *__real_realloc(void *q, size_t n);
void __real_free(void *q);
static int counting;
static long n_alloc, n_free;
void *__wrap_malloc(size_t n) {{ n_alloc += counting; return __real_malloc(n); }}
void *__wrap_calloc(size_t n, size_t k) {{ n_alloc += counting; return __real_calloc(n, k); }}
void *__wrap_realloc(void *q, size_t n) {{ n_alloc += counting; return __real_realloc(q, n); }}
void __wrap_free(void *q) {{ n_free += counting && q; __real_free(q); }}
#ifdef __cplusplus
}}
#endif
#define COUNT(on) (counting = (on))
#else
#define COUNT(on) ((void)0)
#endif

static {p}_state s;

static double now(void) {{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}}

static int cmp(const void *a, const void *b) {{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}}

/* the rows of a file of numbers, n a line; *rows set to their count */
static double *read_rows(const char *path, int n, int *rows) {{
    FILE *f = fopen(path, "r");
    int cap = 64, k = 0, i;
    double *v = (double *)malloc(sizeof(double) * (size_t)n * (size_t)cap);
    if (!f) {{
        fprintf(stderr, "harness: cannot open %s\\n", path);
        exit(2);
    }}
    for (;;) {{
        if (k == cap) v = (double *)realloc(v, sizeof(double) * (size_t)n * (size_t)(cap *= 2));
        for (i = 0; i < n; i++)
            if (fscanf(f, "%lf", &v[(size_t)k * n + i]) != 1) break;
        if (i == 0) break;
        if (i < n) {{
            fprintf(stderr, "harness: %s line %d: %d numbers, expected %d\\n", path, k + 1, i, n);
            exit(2);
        }}
        k++;
    }}
    fclose(f);
    *rows = k;
    return v;
}}

static int step(const double *in, double *out) {{
    int st;
{lay.call}
    return st;
}}

int main(int argc, char **argv) {{
    int n = 0, ne = 0, k, i, p, passes = 20, bad = 0, info_same = 0, nt, narg = 0;
    const char *args[3] = {{0, 0, 0}};
    double *in, *exp_ = NULL, *got, *dt, tol = {TOLERANCE!r}, worst = 0;
    for (i = 1; i < argc; i++) {{
        if (!strcmp(argv[i], "--passes") && i + 1 < argc) passes = atoi(argv[++i]);
        else if (narg < 3) args[narg++] = argv[i];
    }}
    if (!args[0]) {{
        fprintf(stderr, "usage: %s INPUTS [EXPECTED [TOL]] [--passes K]\\n", argv[0]);
        return 2;
    }}
    in = read_rows(args[0], N_IN, &n);
    if (args[1]) {{
        exp_ = read_rows(args[1], N_OUT, &ne);
        if (ne != n) {{
            fprintf(stderr, "harness: %s has %d steps, %s %d\\n", args[0], n, args[1], ne);
            return 2;
        }}
    }}
    if (args[2]) tol = atof(args[2]);
    got = (double *)malloc(sizeof(double) * ((size_t)n * N_OUT + 1));
    COUNT(1);
    k = {p}_init(&s);
    COUNT(0);
    if (k) {{
        fprintf(stderr, "harness: {p}_init failed (%d)\\n", k);
        return 1;
    }}
#ifdef QS_COUNT_ALLOC
    long init_alloc = n_alloc, init_free = n_free;
    n_alloc = n_free = 0;
#endif
    for (k = 0; k < n; k++) {{
        COUNT(1);
        i = step(in + (size_t)k * N_IN, got + (size_t)k * N_OUT);
        COUNT(0);
        if (i < 0) {{
            fprintf(stderr, "harness: step %d failed (%d)\\n", k, i);
            return 1;
        }}
    }}
#ifdef QS_COUNT_ALLOC
    long step_alloc = n_alloc, step_free = n_free;
    n_alloc = n_free = 0;
#endif
    COUNT(1);
    {p}_free(&s);
    COUNT(0);
#ifdef QS_COUNT_ALLOC
    printf("allocations: init %ld (frees %ld), %d steps %ld (frees %ld), free %ld (frees %ld)\\n",
           init_alloc, init_free, n, step_alloc, step_free, n_alloc, n_free);
    return step_alloc || step_free ? 1 : 0;
#endif
    if (!exp_)
        for (k = 0; k < n; k++)
            for (i = 0; i < N_OUT; i++)
                printf(i < N_OUT - 1 ? "%.17g " : "%.17g\\n", got[(size_t)k * N_OUT + i]);
    else {{
        for (k = 0; k < n; k++) {{
            const double *c = got + (size_t)k * N_OUT, *e = exp_ + (size_t)k * N_OUT;
            int same = 1;
            for (i = 0; i < {lay.n_real}; i++) {{
                double d = fabs(c[i] - e[i]);
                if (!(d <= tol * (1 + fabs(e[i])))) bad++;
                if (!(d <= worst)) worst = d;
            }}
            for (i = {lay.n_real}; i < {lay.n_real + lay.n_exact}; i++) bad += c[i] != e[i];
            for (i = {lay.n_real + lay.n_exact}; i < N_OUT; i++) same &= c[i] == e[i];
            info_same += same;
        }}
        printf("check: %d steps, max |C - Python| %.3g on the %d real outputs (tolerance %g (1 + "
               "|expected|)), %d outputs out of tolerance or status different, counts equal "
               "at %d of %d steps: %s\\n", n, worst, {lay.n_real}, tol, bad, info_same, n,
               bad ? "FAIL" : "PASS");
    }}
    dt = (double *)malloc(sizeof(double) * ((size_t)n * (size_t)passes + 1));
    for (p = 0; p < passes && n > 0; p++) {{
        {p}_init(&s);
        for (k = 0; k < n; k++) {{
            double t0 = now();
            step(in + (size_t)k * N_IN, got);
            dt[(size_t)p * n + k] = now() - t0;
        }}
        {p}_free(&s);
    }}
    nt = n * (passes > 0 ? passes : 0);
    qsort(dt, (size_t)nt, sizeof(double), cmp);
    if (nt) fprintf(stderr, "harness: %d steps, step time median %.3f us, p95 %.3f us "
                    "(%d passes)\\n",
            n, dt[nt / 2] * 1e6, dt[(int)(0.95 * (nt - 1))] * 1e6, passes);
    free(dt);
    free(got);
    free(exp_);
    free(in);
    return bad ? 1 : 0;
}}
"""


def example(lay: Layout) -> str:
    """``example.cpp``: a PX4-style module stepping the controller in a loop (C++14)."""
    p, P = lay.prefix, lay.prefix.upper()
    cls = "".join(w.capitalize() for w in p.split("_"))
    return f"""// A PX4-style caller of {p}: the C++ a flight stack wraps around the exported step.
// In PX4 the class would be a ModuleBase/ScheduledWorkItem whose Run() is scheduled every
// {P}_PERIOD_S seconds, reading the state estimate and the trajectory setpoints from uORB
// topics and publishing the command; here main() plays the scheduler for 100 periods around a
// hover with the reference 1 m ahead and 1 m up. The state lives in the object (no heap use
// after init); it is large for an MPC, so the object is static, never on a task's stack.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "{p}.h"

class {cls}Module {{
public:
    bool init() {{ return {p}_init(&state_) == {P}_OK; }}
    ~{cls}Module() {{ {p}_free(&state_); }}

    // One control period: the estimate x, the reference window ref, the command last applied
    // u_prev (as the header lays them out); returns the step's status, the command in u.
    int run(const double *x, const double *ref, const double *u_prev, double *u) {{
        int st;
        (void)u_prev;
{lay.example_call}
        return st;
    }}

private:
    {p}_state state_;
}};

static {cls}Module controller;

int main() {{
    double x[{P}_NX], ref[{P}_REF_LEN], u_prev[{P}_NU], u[{P}_NU];
    int st = {P}_OK, k, i;
    std::memset(x, 0, sizeof x);
    std::memset(ref, 0, sizeof ref);
    std::memset(u_prev, 0, sizeof u_prev);
    if (!controller.init()) {{
        std::fprintf(stderr, "example: init failed\\n");
        return 1;
    }}
    for (k = 0; k < 100; k++) {{
{lay.example}
        st = controller.run(x, ref, u_prev, u);
        if (st < 0) {{
            std::fprintf(stderr, "example: step %d failed (%d)\\n", k, st);
            return 1;
        }}
        for (i = 0; i < {P}_NU; i++) {{
            if (!std::isfinite(u[i])) return 1;
            u_prev[i] = u[i];                  // what the mixer was sent
        }}
    }}
    std::printf("example: %d steps of %g s, last status %d, u =", k, {P}_PERIOD_S, st);
    for (i = 0; i < {P}_NU; i++) std::printf(" %.6g", u[i]);
    std::printf("\\n");
    return 0;
}}
"""


def makefile(prefix: str, sources: list[str], daqp_sources: list[str] = ()) -> str:
    """The export's Makefile (see the module docstring); ``daqp_sources`` are compiled with
    the daqp wheel's flags."""
    from .daqp_copy import DAQP_CFLAGS
    objs = " ".join(s[:-2] + ".o" for s in sources)
    dq = " ".join(s[:-2] + ".o" for s in daqp_sources)
    lib = f"lib{prefix}.a"
    rules = ("daqp/%.o: daqp/%.c\n"
             "\t$(DAQP_CC) $(DAQP_CFLAGS) -c $< -o $@\n\n") if daqp_sources else ""
    return f"""# lib{prefix}.a: the controller's step; harness: replays recorded inputs (README.md);
# example: a C++ caller. make test: the harness against the Python controller's outputs
# (TOL), the heap calls of the steps counted (GNU ld --wrap, 0 expected), the example run.
# quadsyn's files build warning-free with these flags as C99 and as C++ (g++ -x c++).
CC ?= cc
CXX ?= c++
CCLD ?= $(CC)
CFLAGS ?= -O2 -std=c99 -Wall -Wextra -Werror
CXXFLAGS ?= -O2 -std=c++14 -Wall -Wextra -Werror
DAQP_CC ?= $(CC)
DAQP_CFLAGS ?= {DAQP_CFLAGS} -Wall -Wextra -Werror
LDLIBS = -lm
TOL ?= {TOLERANCE:g}
OBJS = {objs}
DAQP_OBJS = {dq}
WRAP = -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free

all: {lib} harness example

{lib}: $(OBJS) $(DAQP_OBJS)
\tar rcs $@ $^

{rules}%.o: %.c
\t$(CC) $(CFLAGS) -c $< -o $@

harness_alloc.o: harness.c
\t$(CC) $(CFLAGS) -DQS_COUNT_ALLOC -c harness.c -o $@

harness: harness.o {lib}
\t$(CCLD) -o $@ harness.o {lib} $(LDLIBS)

harness_alloc: harness_alloc.o {lib}
\t$(CCLD) -o $@ harness_alloc.o {lib} $(LDLIBS) $(WRAP)

example: example.cpp {prefix}.h {lib}
\t$(CXX) $(CXXFLAGS) -o $@ example.cpp {lib} $(LDLIBS)

test: harness harness_alloc example
\t./harness test_inputs.txt test_expected.txt $(TOL) --passes 0
\t./harness_alloc test_inputs.txt
\t./example

clean:
\trm -f *.o {'daqp/*.o ' if daqp_sources else ''}{lib} harness harness_alloc example

.PHONY: all test clean
"""


def write_test_data(folder: Path, inputs, outputs) -> int:
    """``test_inputs.txt`` and ``test_expected.txt``: one step a line, each number as Python
    prints it (the shortest text that reads back as the same double); return the steps."""
    for name, rows in (("test_inputs.txt", inputs), ("test_expected.txt", outputs)):
        rows = np.asarray(rows, float)
        (Path(folder) / name).write_text("".join(" ".join(repr(float(v)) for v in r) + "\n"
                                                 for r in rows))
    return len(inputs)


def readme(lay: Layout, title: str, files: list[str], recorded: str) -> str:
    """``README.md`` of the export."""
    p = lay.prefix
    listing = "\n".join(f"- {f}" for f in files)
    exact = ", ".join(lay.columns[lay.n_real:lay.n_real + lay.n_exact])
    return f"""# {p}: {title}

Generated by `quadsyn export`. The step, its inputs, outputs, units and status codes are
documented in `{p}.h`; `export.json` says what was exported.

{listing}

## Build and test

    make            # lib{p}.a, harness, example
    make test       # needs GNU ld (Linux) for the allocation count

`make test` replays `test_inputs.txt` ({recorded}) through the C step and checks its outputs
against `test_expected.txt`, the Python controller's outputs on the same steps: the first
{lay.n_real} columns ({", ".join(lay.columns[:lay.n_real])}) to |C - Python| <= TOL (1 + |Python|),
TOL = {TOLERANCE:g} (`make test TOL=1e-9` for a tighter check), the next {lay.n_exact}
({exact}) exactly. It then counts the heap calls
inside `{p}_init`, the steps and `{p}_free` (`malloc`, `calloc`, `realloc`, `free` wrapped by the
linker) and fails if a step made one, and runs the C++ example.

Line layout of `test_inputs.txt`: {lay.inputs} numbers, the arrays `{p}_step` takes in order;
of `test_expected.txt`: {lay.n_out} numbers, {", ".join(lay.columns)}.

## Linking into an autopilot

Compile the `.c` files (and `daqp/*.c` where present) as C99 into the flight code, include
`{p}.h` from C or C++ (it has `extern "C"` guards), keep one `{p}_state` per controller
(statically: it holds every work array), call `{p}_init` once, `{p}_step` every period.
Every global symbol, type and macro is prefixed `{p}_` / `{p.upper()}_`, the bundled DAQP's too,
so several exports link into one program.
"""


def emit(folder: Path, lay: Layout, files: list[str], daqp_sources: list[str], title: str,
         recorded: str) -> None:
    """Write the harness, the example, the Makefile and the README of an export whose own
    files are ``files`` (its ``.c`` ones compiled into the library)."""
    folder = Path(folder)
    (folder / "harness.c").write_text(harness(lay))
    (folder / "example.cpp").write_text(example(lay))
    (folder / "Makefile").write_text(makefile(lay.prefix, [f for f in files if f.endswith(".c")],
                                              daqp_sources))
    listing = [f"`{f}`" for f in files] + [
        "`harness.c`: the test harness", "`example.cpp`: a PX4-style C++ caller",
        "`test_inputs.txt`, `test_expected.txt`: the recorded steps", "`Makefile`",
        "`export.json`"] + (["`daqp/`: the DAQP QP solver (MIT), every name prefixed"]
                             if daqp_sources else [])
    (folder / "README.md").write_text(readme(lay, title, listing, recorded))
