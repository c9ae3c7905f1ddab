"""The package's layout holds: the plugin is one distribution, the paper's evaluation another.

The plugin (``pytest_wpgen``) never imports the experiments (``wpgen_experiments``, the
``experiments/`` folder), so installing it installs none of them and no session pays for them.
"""

from __future__ import annotations

import importlib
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
