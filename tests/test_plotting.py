import matplotlib.pyplot as plt
import numpy as np

from quadsyn import plotting as style


def test_a_variant_takes_its_base_colour_with_its_own_line_style():
    style.use(["kin", "dyn", "kin-nodelay", "dyn-nodelay", "nmpc", "nmpc-abs"])
    assert style.line("kin")["color"] == style.line("kin-nodelay")["color"]
    assert style.line("kin")["ls"] == "-" and style.line("kin-nodelay")["ls"] == "--"
    assert len({style.colour(n) for n in ("kin", "dyn", "nmpc")}) == 3
    assert style.line("nmpc-abs")["ls"] != style.line("nmpc")["ls"]


def test_units_are_degrees_for_angles_and_rates():
    assert style.unit("e_psi") == "deg" and style.unit("phi") == "deg"
    assert style.unit("omega_ref") == "deg/s" and style.unit("u_l_ref") == "m/s"
    assert style.display("theta", np.pi / 2) == 90.0
    assert style.display("x", 0.5) == 0.5


def test_noise_is_not_drawn_as_data():
    fig, ax = plt.subplots()
    ax.plot([0, 1, 2], [1e-16, -2e-16, 3e-17])
    assert style.clamp_noise(ax, "m")
    assert ax.get_ylim() == (-1e-3, 1e-3)            # +- the 1 mm floor, not +- 1e-16
    fig2, ax2 = plt.subplots()
    ax2.plot([0, 1], [0.0, 0.5])
    assert not style.clamp_noise(ax2, "m")
    plt.close("all")


def test_importing_the_figure_modules_changes_no_rcparams():
    """The look is applied only inside ``with style():`` (importing changes no rcParams but the
    Agg backend)."""
    import subprocess
    import sys
    code = ("import matplotlib; before = dict(matplotlib.rcParams)\n"
            "import quadsyn.cli, quadsyn.report.validate_report, quadsyn.report.identify_report\n"
            "import quadsyn.controllers.motor_figures\n"
            "import quadsyn.controllers.terminal_region_figures\n"
            "after = dict(matplotlib.rcParams)\n"
            "print(sorted(k for k in before if before[k] != after[k]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert set(eval(out.stdout)) <= {"backend", "backend_fallback"}


def test_the_style_applies_inside_its_context_only():
    import matplotlib
    grid = matplotlib.rcParams["axes.grid"]
    with style.style():
        assert matplotlib.rcParams["axes.grid"] is True
        assert matplotlib.rcParams["font.size"] == style.RC["font.size"]
    assert matplotlib.rcParams["axes.grid"] == grid
