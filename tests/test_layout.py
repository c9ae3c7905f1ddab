"""The package's layout holds: the plugin is one distribution, the paper's evaluation another.

The plugin (``pytest_wpgen``) never imports the experiments (``wpgen_experiments``, the
``experiments/`` folder), so installing it installs none of them and no session pays for them.
"""

from __future__ import annotations

import subprocess
import sys

IMPORT_EVERY_MODULE = """
import importlib, pkgutil, sys, warnings
import pytest_wpgen
warnings.simplefilter("error")           # and no module warns on import (deprecated aliases warn on use)
names = [m.name for m in pkgutil.walk_packages(pytest_wpgen.__path__, "pytest_wpgen.")]
for name in names:
    importlib.import_module(name)
print(len(names), "modules;", sorted(m for m in sys.modules if m.split(".")[0] == "wpgen_experiments"))
"""


def test_no_module_of_the_plugin_imports_the_experiments():
    done = subprocess.run([sys.executable, "-c", IMPORT_EVERY_MODULE], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    count, imported = done.stdout.strip().split(" modules; ")
    assert int(count) > 40                       # the walk found the package's modules
    assert imported == "[]", f"the plugin imported {imported}"


def test_the_engine_subpackage_is_not_shadowed_by_the_decorator():
    import pytest_wpgen
    from pytest_wpgen import engine

    assert callable(pytest_wpgen.search) and pytest_wpgen.search.__module__ == "pytest_wpgen.plugin.marker"
    assert engine.__name__ == "pytest_wpgen.engine" and engine.run_search is pytest_wpgen.run_search


def _imports_of_the_plugin():
    """(file, line, module) of every ``import``/``from ... import`` in the plugin's source, those inside
    functions included (the plugin imports most of its core lazily), relative ones resolved."""
    import ast
    from pathlib import Path

    import pytest_wpgen

    root = Path(pytest_wpgen.__file__).parent
    for path in sorted(root.rglob("*.py")):
        package = ["pytest_wpgen", *path.relative_to(root).parent.parts]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom):
                base = package[: len(package) - node.level + 1] if node.level else []
                module = ".".join(base + ([node.module] if node.module else []))
                yield path, node.lineno, module, [a.name for a in node.names]
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    yield path, node.lineno, alias.name, []


def test_every_import_in_the_plugin_names_a_module_that_exists():
    """Lazy imports too: a moved module may not leave an import inside a function behind."""
    import importlib.util

    missing = []
    for path, line, module, names in _imports_of_the_plugin():
        if module.split(".")[0] != "pytest_wpgen":
            assert module.split(".")[0] != "wpgen_experiments", f"{path}:{line} imports the experiments"
            continue
        if importlib.util.find_spec(module) is None:
            missing.append(f"{path.name}:{line} {module}")
            continue
        for name in names:                    # `from package import module`
            if importlib.util.find_spec(module).submodule_search_locations is not None \
                    and importlib.util.find_spec(f"{module}.{name}") is None:
                spec_module = importlib.import_module(module)
                if not hasattr(spec_module, name) and name not in getattr(spec_module, "_LAZY", {}):
                    missing.append(f"{path.name}:{line} {module}.{name}")
    assert not missing, "imports of modules that do not exist: " + ", ".join(missing)


def test_the_engine_imports_nothing_of_the_plugin_the_test_run_or_the_evidence():
    """The layers: plugin -> testing/evidence -> engine -> vessels; never back up."""
    upward = ("pytest_wpgen.plugin", "pytest_wpgen.testing", "pytest_wpgen.evidence")
    found = [f"{path.name}:{line} {module}" for path, line, module, _ in _imports_of_the_plugin()
             if "engine" in path.parts and module.startswith(upward)]
    assert not found, "the engine imports " + ", ".join(found)


def test_moved_public_names_still_work_with_a_deprecation_warning():
    import pytest

    import pytest_wpgen
    from pytest_wpgen import engine, vessels

    with pytest.warns(DeprecationWarning, match="pytest_wpgen.Vessel is deprecated"):
        assert pytest_wpgen.Vessel is vessels.Vessel
    with pytest.warns(DeprecationWarning, match="pytest_wpgen.SearchSpace is deprecated"):
        assert pytest_wpgen.SearchSpace is engine.SearchSpace
    import pytest_wpgen.oracles.classify as old_classify
    from pytest_wpgen.engine import classify

    with pytest.warns(DeprecationWarning, match="pytest_wpgen.oracles.classify is deprecated"):
        assert old_classify.classify_trajectory is classify.classify_trajectory


def test_the_public_api_is_what_users_use():
    import pytest_wpgen

    assert set(pytest_wpgen.__all__) >= {"search", "run_search", "SearchResult", "Case", "Waypoints", "vessels",
                                         "SimulatedVessel", "Trajectory", "oracles", "profiles"}
    assert not {"Vessel", "SearchSpace"} & set(pytest_wpgen.__all__)
    for name in pytest_wpgen.__all__:
        assert getattr(pytest_wpgen, name) is not None
