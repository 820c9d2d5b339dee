"""The top-level API (``selfmotion``) and the plotting package's exports."""

from __future__ import annotations

import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

import selfmotion
import selfmotion.plotting

ROOT = Path(__file__).resolve().parent.parent


def _modules_after(statement: str) -> set[str]:
    """The modules loaded by ``statement`` in a fresh interpreter (no MPLBACKEND or other set-up)."""
    code = f"import sys; {statement}; print('\\n'.join(sorted(sys.modules)))"
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT / "src")}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 0, result.stderr
    return set(result.stdout.split())


def test_importing_selfmotion_imports_neither_matplotlib_nor_pinocchio():
    loaded = _modules_after("import selfmotion")
    assert "selfmotion" in loaded and "selfmotion.pointwise.evaluate" not in loaded  # every name on first use
    loaded = _modules_after("import selfmotion; selfmotion.kinetics")
    assert "selfmotion.pointwise.evaluate" in loaded
    assert not {name for name in loaded if name.split(".")[0] in ("matplotlib", "pinocchio", "plotly", "scipy")}


@pytest.mark.slow
def test_importing_the_plotting_package_does_not_import_matplotlib():
    loaded = _modules_after("import selfmotion.plotting")
    assert "selfmotion.plotting" in loaded and "matplotlib" not in loaded
    # Asking for a plot function imports it (and Matplotlib only when it draws).
    loaded = _modules_after("from selfmotion.plotting import plot_curve_kinetics")
    assert "selfmotion.plotting.curve" in loaded


def test_no_module_selects_a_matplotlib_backend_on_import():
    offenders = [str(path.relative_to(ROOT)) for path in sorted((ROOT / "src").rglob("*.py"))
                 if re.search(r"^\s*matplotlib\.use\(", path.read_text(), re.M)]
    assert not offenders


@pytest.mark.parametrize("name", [n for n in selfmotion.__all__ if n != "__version__"])
def test_every_top_level_name_resolves_to_its_defining_module(name):
    obj = getattr(selfmotion, name)
    module = selfmotion._PUBLIC.get(name)
    if module is not None:
        assert obj is getattr(importlib.import_module(module), name)
    assert obj.__module__.startswith("selfmotion.")
    assert name in dir(selfmotion)


def test_the_error_classes_are_all_selfmotion_errors():
    errors = [getattr(selfmotion, n) for n in selfmotion.__all__
              if inspect.isclass(getattr(selfmotion, n, None)) and n.endswith("Error")]
    assert len(errors) >= 10
    assert all(issubclass(error, selfmotion.SelfMotionError) for error in errors)


def test_atlas_and_kinetics_are_the_functions_whatever_was_imported_first():
    import selfmotion.atlases.run  # noqa: F401 - a submodule import must not rebind the top-level names
    import selfmotion.pointwise.evaluate  # noqa: F401

    assert not hasattr(sys.modules["selfmotion"], "__path__") or "kinetics" not in {
        info.name for info in __import__("pkgutil").iter_modules(selfmotion.__path__)}  # no module named like it
    assert "atlas" not in {info.name for info in __import__("pkgutil").iter_modules(selfmotion.__path__)}

    assert selfmotion.atlas is sys.modules["selfmotion.atlases.run"].atlas
    assert selfmotion.kinetics is sys.modules["selfmotion.pointwise.evaluate"].kinetics


def test_unknown_names_raise_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        selfmotion.nope  # noqa: B018
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        selfmotion.plotting.nope  # noqa: B018


def test_plotting_exports_its_plot_functions():
    names = [n for n in selfmotion.plotting.__all__ if n.startswith("plot_")]
    defined = {m for path in (ROOT / "src" / "selfmotion" / "plotting").glob("*.py")
               for m in re.findall(r"^def (plot_\w+)", path.read_text(), re.M)}
    assert set(names) == defined  # every public plot function of the plotting modules, and nothing else
    assert {"plot_curve_kinetics", "plot_simulation_comparison", "plot_atlas", "plot_fastest"} <= set(names)
    for name in selfmotion.plotting.__all__:
        assert callable(getattr(selfmotion.plotting, name))


def test_readme_and_examples_import_only_public_top_level_paths():
    sources = {"README.md": (ROOT / "README.md").read_text()}
    sources.update({f"examples/{p.name}": p.read_text() for p in sorted((ROOT / "examples").glob("*.py"))})
    allowed = {"selfmotion", "selfmotion.plotting"}
    for name, text in sources.items():
        used = set(re.findall(r"^\s*(?:from|import)\s+(selfmotion[\w.]*)", text, re.M))
        assert used and used <= allowed, f"{name} imports {sorted(used - allowed)}"


def test_the_package_declares_its_type_hints():
    from importlib.resources import files

    assert files("selfmotion").joinpath("py.typed").is_file()
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert re.search(r'\[tool\.setuptools\.package-data\]\s*selfmotion = \[[^\]]*"py\.typed"', pyproject)


def test_no_module_imports_a_private_name_of_another():
    import ast

    offenders = []
    for path in sorted((ROOT / "src" / "selfmotion").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module != "__future__":
                offenders += [f"{path.relative_to(ROOT)}:{node.lineno}: {alias.name}" for alias in node.names
                              if alias.name.startswith("_") and not alias.name.startswith("__")]
    assert not offenders, offenders


def test_every_public_name_is_in_the_glossary():
    text = (ROOT / "docs" / "conventions.md").read_text()
    glossary = text[text.index("## Glossary"):]
    missing = [name for name in selfmotion.__all__ if name != "__version__" and f"sm.{name}" not in glossary]
    assert not missing, f"docs/conventions.md's glossary does not list: {missing}"


def test_a_public_name_is_bound_in_the_package_after_its_first_use():
    """Imported on first use, then bound: sm.kinetics in a loop costs no import_module per call (issue 23)."""
    assert selfmotion.kinetics is sys.modules["selfmotion.pointwise.evaluate"].kinetics
    assert vars(selfmotion)["kinetics"] is selfmotion.kinetics
