"""The API reference: Sphinx builds it with warnings as errors; every public name is documented."""

from __future__ import annotations

import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

import smc_mm
import smc_mm.laws

sphinx = pytest.importorskip("sphinx")
from sphinx.pycode import ModuleAnalyzer  # noqa: E402

DOCS = Path(__file__).resolve().parents[1] / "docs" / "api"


def _own_doc(obj) -> str:
    """The object's own docstring ('' when it has none or only a generated signature)."""
    doc = obj.__dict__.get("__doc__") if inspect.isclass(obj) else getattr(obj, "__doc__", None)
    doc = (doc or "").strip()
    name = getattr(obj, "__name__", "")
    return "" if inspect.isclass(obj) and doc.startswith(f"{name}(") else doc


def _data_doc(module, name: str) -> str:
    """The ``#:`` comment or the string literal after ``name = ...`` in its defining module."""
    for mod_name in (module.__name__, *(m for m in _defining_modules(module, name))):
        docs = ModuleAnalyzer.for_module(mod_name).find_attr_docs()
        text = "".join(docs.get(("", name), []))
        if text.strip():
            return text
    return ""


def _defining_modules(module, name: str):
    """Submodules of ``module``'s package that bind ``name`` to the same object."""
    obj = getattr(module, name)
    for mod in list(sys.modules.values()):
        if getattr(mod, "__name__", "").startswith("smc_mm") and getattr(mod, name, None) is obj:
            yield mod.__name__


@pytest.mark.parametrize("module", [smc_mm, smc_mm.laws], ids=lambda m: m.__name__)
def test_every_public_name_has_a_docstring(module):
    """Each name of __all__: a class or function with its own docstring, or documented data."""
    missing = []
    for name in module.__all__:
        if name == "__version__":
            continue
        obj = getattr(module, name)
        if inspect.isclass(obj) or callable(obj):
            ok = bool(_own_doc(obj))
        else:
            ok = bool(_data_doc(module, name))
        if not ok:
            missing.append(name)
    assert not missing, f"undocumented public names: {missing}"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The HTML docs built by ``sphinx-build -W`` (its process result and output folder)."""
    out = tmp_path_factory.mktemp("docs") / "html"
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-E", "-b", "html"]
        + [str(DOCS), str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    return proc, out


def test_sphinx_builds_with_warnings_as_errors(built):
    """sphinx-build -W: no RST error in any docstring; the pages hold what they promise."""
    proc, out = built
    assert proc.returncode == 0, proc.stderr[-3000:]
    top = (out / "toplevel.html").read_text(encoding="utf-8")
    body = top[top.index("<tbody>") : top.index("</tbody>")]
    rows = re.findall(r"<tr class=\"row-(?:odd|even)\">(.*?)</tr>", body, re.S)
    public = [n for n in smc_mm.__all__ if not n.startswith("_")]
    assert len(rows) == len(public)
    unlinked = [n for n, r in zip(public, rows) if "href=" not in r.split("</td>")[0]]
    assert not unlinked, f"public names without a documented target: {unlinked}"
    laws = (out / "laws.html").read_text(encoding="utf-8")
    assert "mathjax" in laws.lower() and laws.count('class="math') >= 50  # the laws' formulas
    for law in ("smc", "integral_smc", "terminal_smc", "super_twisting", "adaptive_smc"):
        assert f'id="module-smc_mm.laws.{law}"' in laws, law  # its module docs: the mathematics
    for name in smc_mm.laws.__all__:
        assert f'id="smc_mm.laws.{name}"' in laws, name
    cli = (out / "cli.html").read_text(encoding="utf-8")
    parser_mod = importlib.import_module("smc_mm.cli")
    for command in ("paper", "run", "sweep", "replay", "init"):
        assert f"smc-mm {command}" in cli, command
    assert parser_mod._parser().format_usage().split()[1] in cli
    scenario = (out / "scenario.html").read_text(encoding="utf-8")
    assert "ee_path" in scenario and "[controller]" in scenario


def test_docs_load_no_remote_script_and_carry_mathjax(built):
    """Every page's scripts, styles and links to code are local: MathJax is in _static."""
    proc, out = built
    assert proc.returncode == 0, proc.stderr[-3000:]
    remote = re.compile(r"""<(?:script|link|img)\b[^>]*(?:src|href)=["'](?:https?:)?//""", re.I)
    pages = sorted(out.rglob("*.html"))
    assert len(pages) >= 10
    offenders = {p.name: remote.findall(p.read_text(encoding="utf-8")) for p in pages}
    assert not {k: v for k, v in offenders.items() if v}
    laws = (out / "laws.html").read_text(encoding="utf-8")
    srcs = re.findall(r"""<script[^>]*src=["']([^"']*mathjax[^"']*)["']""", laws, re.I)
    assert srcs and all((out / s.split("?")[0]).is_file() for s in srcs), srcs


@pytest.mark.browser
def test_formulas_render_with_the_network_off(built):
    """In headless Chromium with every non-file request refused, MathJax typesets the laws."""
    from browser import browser_page

    proc, out = built
    assert proc.returncode == 0, proc.stderr[-3000:]
    refused = []
    with browser_page() as page:
        page.context.set_offline(True)

        def refuse(route):
            if not route.request.url.startswith(("file:", "data:", "blob:")):
                refused.append(route.request.url)
                return route.abort()
            return route.continue_()

        page.route("**/*", refuse)
        page.goto((out / "laws.html").as_uri())
        page.wait_for_function(
            "() => document.querySelectorAll('mjx-container').length >= 50", timeout=60_000
        )
        raw = page.evaluate(
            "() => Array.from(document.querySelectorAll('.math')).filter("
            "e => !e.querySelector('mjx-container')).length"
        )
    assert refused == [] and raw == 0  # every formula typeset, nothing fetched from outside
