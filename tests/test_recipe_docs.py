"""docs/recipes.md is generated from the specs (quadsyn.recipe_docs) and every key is documented."""

import dataclasses
import importlib
import pkgutil

import quadsyn
from quadsyn import recipe_docs
from quadsyn.spec import Spec


def _quadsyn_specs() -> list[type[Spec]]:
    for m in pkgutil.walk_packages(quadsyn.__path__, "quadsyn."):
        if "_vendor" not in m.name and not m.name.endswith("__main__"):
            importlib.import_module(m.name)
    out, todo = [], list(Spec.__subclasses__())
    while todo:
        cls = todo.pop()
        todo += cls.__subclasses__()
        if cls.__module__.startswith("quadsyn.") and cls not in out:
            out.append(cls)
    return sorted(out, key=lambda c: (c.__module__, c.__name__))


def test_the_committed_recipe_reference_is_up_to_date():
    text = recipe_docs.render()
    committed = recipe_docs.DOC_PATH.read_text() if recipe_docs.DOC_PATH.is_file() else ""
    assert committed == text, (f"docs/recipes.md is stale: run {recipe_docs.COMMAND} "
                               "(and commit the file)")


def test_every_option_of_every_spec_has_a_doc():
    specs = _quadsyn_specs()
    assert len(specs) > 30
    missing = [f"{cls.__module__}.{cls.__name__}.{o.key}" for cls in specs
               for o in cls.options() if not o.doc.strip()]
    assert not missing, f"options without doc=: {', '.join(missing)}"


def test_every_spec_section_of_the_reference_has_a_table():
    text = recipe_docs.render()
    for title in ("## `identify`", "### `identify.logs`", "## `simulate_log`", "## `vehicle`",
                  "### `lyapunov_nmpc` (velocity level)", "### `rigid_body` (takes motor inputs)",
                  "#### `plant.wind`", "### `validate.scenarios`", "### `figure_eight`"):
        assert f"\n{title}\n" in text, title
    assert "| `filter_lambda` | float | `1` | > 0, <= 100 | rad/s |" in text


def test_options_list_kind_default_range_and_unit():
    from quadsyn.sim.perturbations import WindSpec
    opts = {o.key: o for o in WindSpec.options()}
    assert opts["height_m"].kind == "float" and opts["height_m"].accepts == "> 0"
    assert opts["height_m"].default == 5.0 and opts["height_m"].unit == "m"
    assert opts["sigma_mps"].kind == "vector or null" and not opts["sigma_mps"].required
    assert [f.name for f in dataclasses.fields(WindSpec)] == [o.key for o in WindSpec.options()]
