"""The modules moved by the layer split keep their old names for one release: each old name
imports, hands out the very objects of its new home, and warns (`onlineq.experiments.moved`)."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

import onlineq.experiments as ex
from onlineq.experiments.moved import MOVED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_module_name_still_imports_and_warns(old: str) -> None:
    new = MOVED[old]
    targets = (new,) if isinstance(new, str) else new
    alias = importlib.import_module(f"onlineq.experiments.{old}")
    home = importlib.import_module(f"onlineq.experiments.{targets[0]}")
    name = next(n for n in sorted(vars(home)) if not n.startswith("_"))
    with pytest.warns(DeprecationWarning, match=f"moved to onlineq.experiments.{targets[0]}"):
        got = getattr(alias, name)
    assert got is getattr(home, name)


def test_old_style_imports_give_the_same_objects_and_load_no_second_copy() -> None:
    with pytest.warns(DeprecationWarning):
        from onlineq.experiments.store.layout import RUNS
        from onlineq.experiments.sweep import SweepConfig
    from onlineq.experiments.sweeps.spec import SweepConfig as New
    from onlineq.experiments.sweeps.store.layout import RUNS as NEW_RUNS

    assert SweepConfig is New and RUNS is NEW_RUNS
    assert not any(
        m.startswith("onlineq.experiments.store.") and hasattr(sys.modules[m], "__file__")
        for m in sys.modules
    )


def test_the_experiments_stay_the_package_names_and_reproduce_moved() -> None:
    assert ex.figure_4.__name__ == "figure_4" and callable(ex.table_2)  # functions, not modules
    with pytest.warns(DeprecationWarning, match="onlineq.reproduce"):
        from onlineq.experiments import reproduce
    import onlineq.reproduce

    assert reproduce is onlineq.reproduce.reproduce
    with pytest.warns(DeprecationWarning, match="onlineq.reproduce"):
        from onlineq.report import reproduce as old
    assert old is reproduce


def test_an_unknown_name_is_still_an_attribute_error() -> None:
    with pytest.raises(AttributeError):
        ex.no_such_module  # noqa: B018
    with pytest.raises(AttributeError, match="has no attribute"):
        importlib.import_module("onlineq.experiments.stats").no_such_name  # noqa: B018


def test_a_fresh_interpreter_imports_an_old_name_first() -> None:
    """Before anything else of the lab is loaded (the aliases are installed by the package)."""
    code = (
        "import warnings; warnings.simplefilter('error')\n"
        "import onlineq.experiments.grid_variants as g\n"
        "try:\n    g.Study\nexcept DeprecationWarning as e:\n    print('warned', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "warned onlineq.experiments.grid_variants moved to" in out.stdout
