"""Sphinx configuration of the smc_mm API reference (build: see the README, "API docs").

autodoc reads the docstrings of the installed package, napoleon parses their Google style,
mathjax renders the ``.. math::`` of the control laws.  MathJax itself comes from the
``sphinx-mathjax-offline`` package (the ``docs`` extra): its files are copied into
``_static/mathjax`` and the pages load them from there, so the built docs render their
formulas with no network (no CDN script).  The ``smc-mm-cli`` directive below prints the CLI's own
``--help`` text, so the page cannot drift from the parser.
"""

from __future__ import annotations

import argparse

from docutils import nodes
from docutils.parsers.rst import Directive

import smc_mm

project = "smc_mm"
author = "smc_mm developers"
release = smc_mm.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",  # (the package's module name has hyphens)
]
napoleon_google_docstring = True
napoleon_numpy_docstring = False
# "Attributes:" as fields of the class, not as a second description of each dataclass field.
napoleon_use_ivar = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
# Type hints name numpy/pandas/pinocchio classes this build does not cross-reference.
nitpicky = False
suppress_warnings = ["ref.python"]
html_theme = "alabaster"
html_static_path: list[str] = []
exclude_patterns = ["_build"]


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


class CliHelp(Directive):
    """``.. smc-mm-cli::``: the ``--help`` of ``smc-mm`` and of each subcommand."""

    def run(self):
        """One section per command, its help text as a literal block."""
        from smc_mm.cli import _parser

        parser = _parser()
        out = [nodes.literal_block(text=parser.format_help())]
        for name, sub in _subcommands(parser).items():
            section = nodes.section(ids=[f"cli-{name}"])
            section += nodes.title(text=f"smc-mm {name}")
            section += nodes.literal_block(text=sub.format_help())
            out.append(section)
        return out


# Where the pages document each public name (the modules that define them).
DOCUMENTED_MODULES = (
    "smc_mm.laws",
    "smc_mm.controllers",
    "smc_mm.engine",
    "smc_mm.batch",
    "smc_mm.robot",
    "smc_mm.scenario",
    "smc_mm.simulator",
    "smc_mm.result",
    "smc_mm.metrics",
    "smc_mm.reference",
    "smc_mm.ik",
    "smc_mm.trajectories",
    "smc_mm.actuators",
    "smc_mm.switching",
    "smc_mm.robustness",
    "smc_mm.errors",
)


def home_of(name: str) -> str | None:
    """The documented module that exports ``smc_mm.<name>`` (the first in the list above)."""
    import importlib

    obj = getattr(smc_mm, name)
    for mod_name in DOCUMENTED_MODULES:
        mod = importlib.import_module(mod_name)
        public = getattr(mod, "__all__", None)
        if public is None:  # a module without __all__ (errors) documents what it defines
            public = [n for n, v in vars(mod).items() if getattr(v, "__module__", "") == mod_name]
        if name in public and getattr(mod, name) is obj:
            return mod_name
    return None


def _defining(name: str) -> str:
    """The smc_mm submodule whose source assigns ``name`` (for data re-exported by a package)."""
    import sys

    obj = getattr(smc_mm, name)
    for mod_name, mod in sorted(sys.modules.items()):
        if mod_name.startswith("smc_mm.") and vars(mod).get(name) is obj:
            try:
                from sphinx.pycode import ModuleAnalyzer

                if ("", name) in ModuleAnalyzer.for_module(mod_name).find_attr_docs():
                    return mod_name
            except Exception:  # a compiled or source-less module: look further
                continue
    return home_of(name) or "smc_mm"


class PublicNames(Directive):
    """``.. smc-mm-names::``: a table of ``smc_mm.__all__``, each linked to its documentation."""

    def run(self):
        """The table, parsed from generated reStructuredText."""
        from docutils.statemachine import StringList

        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 30 70", ""]
        lines += ["   * - name", "     - what it is"]
        for name in smc_mm.__all__:
            if name.startswith("_"):
                continue
            home = home_of(name)
            if home is None:
                raise self.error(f"smc_mm.{name} is in no documented module's __all__")
            obj = getattr(smc_mm, name)
            doc = (getattr(obj, "__doc__", None) or "").strip().splitlines()
            if not callable(obj):  # data: its ``#:`` comment or the string after it
                from sphinx.pycode import ModuleAnalyzer

                doc = ModuleAnalyzer.for_module(home).find_attr_docs().get(("", name), [])
                if not doc:
                    defining = getattr(obj, "__module__", None) or _defining(name)
                    found = ModuleAnalyzer.for_module(defining).find_attr_docs()
                    doc = found.get(("", name), [])
            first = doc[0].strip() if doc else "(data)"
            lines += [f"   * - :py:obj:`{name} <{home}.{name}>`", f"     - {first}"]
        node = nodes.container()
        self.state.nested_parse(StringList(lines), self.content_offset, node)
        return [node]


def setup(app):
    """Register the directives."""
    app.add_directive("smc-mm-cli", CliHelp)
    app.add_directive("smc-mm-names", PublicNames)
