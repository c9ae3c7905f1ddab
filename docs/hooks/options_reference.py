"""MkDocs hook: the options reference (docs/options.md) is generated from the plugin's options module.

Each field of the module's ``Settings`` that carries an ``Option`` *is* a command-line option and ini
setting of the plugin (see the module's docstring); :func:`options` of that module lists them in
order. This hook replaces the marker :data:`PLACEHOLDER` in ``options.md`` with one section per
option: its flag and value, its ini name, its default and its help, all read from the module at
build time, so the page cannot fall behind the code. A page without the marker, or a module
without options, fails the build.

The module is :data:`OPTIONS_MODULE`; the repository this file belongs to is put first on
``sys.path`` so that the checkout being documented is the one imported.
"""

from __future__ import annotations

import dataclasses
import html
import importlib
import sys
from pathlib import Path
from types import ModuleType

#: Where the options live.
OPTIONS_MODULE = "pytest_wpgen.plugin.options"

#: The line of docs/options.md that the generated reference replaces.
PLACEHOLDER = "<!-- wpgen: options reference -->"
PAGE = "options.md"

ROOT = Path(__file__).resolve().parents[2]


def load_options_module() -> ModuleType:
    """:data:`OPTIONS_MODULE`, imported from this checkout."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    return importlib.import_module(OPTIONS_MODULE)


def declared_options(module: ModuleType) -> list[tuple[dataclasses.Field, object]]:
    """(Settings field, Option) of every option, in the order of ``Settings``."""
    return [(f, f.metadata["option"]) for f in dataclasses.fields(module.Settings) if "option" in f.metadata]


def default_text(module: ModuleType, field: dataclasses.Field, opt) -> str:
    """The value an option has when it is given neither on the command line nor in the ini file.

    It is what the option's own parser makes of "not given". Where that is None, the module's
    ``DEFAULT_<FIELD>`` constant applies when it has one (the marker's value, where the marker has
    the setting, comes before it); otherwise the option is simply not set.
    """
    value = opt.parse(opt.flag, None, Path("."))
    if value is None:
        constant = getattr(module, f"DEFAULT_{field.name.upper()}", None)
        return "not set" if constant is None else f"`{constant}`"
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, Path):
        return f"`{value.as_posix()}` (relative to pytest's rootdir)"
    if value == ():
        return "not set"
    return f"`{value}`"


def _text(s: str) -> str:
    """Plain text for Markdown: no HTML, no emphasis, no code by accident."""
    s = html.escape(s, quote=False)
    for ch in "\\`*_[]":
        s = s.replace(ch, "\\" + ch)
    return s


def render(module: ModuleType) -> str:
    """The reference, one section per option."""
    declared = declared_options(module)
    if not declared:
        raise ValueError(f"{module.__name__} declares no options (no Settings field carries an Option)")
    out = [f"*Generated from `{module.__name__}` when the site was built: {len(declared)} options.*", ""]
    out += ["| option | ini setting | default |", "|---|---|---|"]
    for field, opt in declared:
        out.append(f"| [`{opt.flag}`](#{opt.ini.replace('_', '-')}) | `{opt.ini}` | {default_text(module, field, opt)} |")
    out.append("")
    for field, opt in declared:
        usage = opt.flag if opt.is_flag else f"{opt.flag}={opt.metavar}"
        ini = f"{opt.ini} = true" if opt.is_flag else f"{opt.ini} = {opt.metavar}"
        out += [
            f"### `{opt.flag}` {{#{opt.ini.replace('_', '-')}}}",
            "",
            _text(opt.help[:1].upper() + opt.help[1:]) + ".",
            "",
            f"- command line: `{usage}`" + (" (a flag: no value)" if opt.is_flag else ""),
            f"- ini setting: `{ini}`",
            f"- default: {default_text(module, field, opt)}",
            "",
        ]
    return "\n".join(out)


def on_page_markdown(markdown: str, page, config, files) -> str:
    if page.file.src_uri != PAGE:
        return markdown
    if PLACEHOLDER not in markdown:
        raise ValueError(f"docs/{PAGE} lost its marker {PLACEHOLDER!r}: the options reference has nowhere to go")
    return markdown.replace(PLACEHOLDER, render(load_options_module()))
