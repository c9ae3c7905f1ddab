"""The documentation site builds strictly, and its options reference cannot fall behind the options module."""

from __future__ import annotations

import html
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HOOK = ROOT / "docs" / "hooks" / "options_reference.py"


def load_hook():
    spec = importlib.util.spec_from_file_location("wpgen_docs_options_reference", HOOK)
    hook = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hook)
    return hook


def declared_flags() -> list[tuple[str, str]]:
    """(flag, ini name) of every option, as the options module itself lists them."""
    module = load_hook().load_options_module()
    flags = [(opt.flag, opt.ini) for opt in module.options()]
    assert flags, f"{module.__name__} lists no options"
    return flags


def test_the_generated_reference_has_every_option():
    hook = load_hook()
    text = hook.render(hook.load_options_module())
    for flag, ini in declared_flags():
        assert f"### `{flag}`" in text, f"{flag} has no section in the options reference"
        assert f"`{ini}" in text, f"the ini name {ini} is missing from the options reference"


def test_the_site_builds_strictly_and_lists_every_option(tmp_path):
    for module in ("mkdocs", "material"):
        if importlib.util.find_spec(module) is None:
            pytest.skip(f"{module} is not installed: python -m pip install 'mkdocs>=1.6.1' 'mkdocs-material>=9.8.3'")
    site = tmp_path / "site"
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")          # mkdocs-material's end-of-life banner
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file", str(ROOT / "mkdocs.yml"),
         "--site-dir", str(site)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    log = run.stdout + run.stderr
    assert run.returncode == 0, f"mkdocs build --strict failed:\n{log}"
    assert "WARNING" not in log, log

    assert not (site / "campaign").exists(), "docs/campaign/ must not be copied into the site"
    assert not (site / "hooks").exists(), "docs/hooks/ must not be copied into the site"

    page = (site / "options.html").read_text(encoding="utf-8")
    headings = {m.group(1): html.unescape(re.sub(r"<[^>]+>", "", m.group(2)))
                for m in re.finditer(r'<h3 id="([^"]+)">(.*?)</h3>', page, re.S)}
    for flag, ini in declared_flags():
        anchor = ini.replace("_", "-")
        assert anchor in headings, f"the options page has no section for {flag}"
        assert flag in headings[anchor], f"the section #{anchor} does not name {flag}"
        assert f"<code>{ini}" in page, f"the options page does not give the ini name {ini}"
    assert len(headings) == len(declared_flags()), sorted(headings)
