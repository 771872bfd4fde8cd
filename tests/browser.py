"""Headless Chromium for the viewer tests: Debian's /usr/bin/chromium driven by Playwright.

``chromium_or_skip()`` skips a test when there is no browser on a developer's machine, and fails
it in CI (env ``CI`` set), where .ci/install_browser.sh must have installed it.  WebGL runs in
software (SwiftShader through ANGLE).  Screenshot helpers return RGB arrays in [0, 255].
"""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
ARGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-quic",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
]
VIEWPORT = {"width": 800, "height": 600}


def chromium_or_skip() -> Path:
    """The Chromium binary; skip without it, except in CI, where its absence fails the test."""
    if CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK):
        return CHROMIUM
    if os.environ.get("CI"):
        pytest.fail(f"{CHROMIUM} is missing in CI; .ci/install_browser.sh must install chromium")
    pytest.skip(f"{CHROMIUM} not installed (run .ci/install_browser.sh)")


_PLAYWRIGHT = None


def _playwright():
    """One Playwright driver per test session (its sync API cannot be nested), stopped at exit."""
    global _PLAYWRIGHT
    if _PLAYWRIGHT is None:
        try:
            from playwright.sync_api import sync_playwright
        except ImportError:
            if os.environ.get("CI"):
                pytest.fail("playwright is not installed in CI; it belongs to the 'test' extra")
            pytest.skip("playwright is not installed (pip install '.[test]')")
        _PLAYWRIGHT = sync_playwright().start()
        atexit.register(_PLAYWRIGHT.stop)
    return _PLAYWRIGHT


@contextlib.contextmanager
def browser_page() -> Iterator:
    """A page of a freshly launched headless Chromium with a new user-data-dir; closed on exit.

    The page's uncaught JavaScript errors collect in ``page.js_errors``.
    """
    binary = chromium_or_skip()
    pw = _playwright()
    with tempfile.TemporaryDirectory(prefix="smc-mm-chromium-") as profile:
        context = pw.chromium.launch_persistent_context(
            profile, executable_path=str(binary), headless=True, args=ARGS, viewport=VIEWPORT
        )
        try:
            page = context.pages[0] if context.pages else context.new_page()
            errors: list[str] = []
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.js_errors = errors  # type: ignore[attr-defined]
            yield page
        finally:
            context.close()


def next_frames(page, n: int = 3) -> None:
    """Let the page render n animation frames (meshcat draws on requestAnimationFrame)."""
    page.evaluate(
        """(n) => new Promise(done => {
            const step = k => k <= 0 ? done() : requestAnimationFrame(() => step(k - 1));
            step(n);
        })""",
        n,
    )


def screenshot(page) -> np.ndarray:
    """The page as an (H, W, 3) uint8 RGB array."""
    from PIL import Image

    png = page.screenshot(type="png")
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def canvas_is_webgl(page) -> bool:
    """Whether meshcat's renderer draws into a WebGL context."""
    return bool(
        page.evaluate(
            """() => { const gl = viewer.renderer.getContext();
                       return !!gl && typeof gl.drawArrays === 'function'; }"""
        )
    )


def hue_pixels(img: np.ndarray, rgb: tuple[int, int, int], tol: float = 0.12) -> int:
    """Pixels whose chromaticity r:g:b matches ``rgb`` within ``tol`` (shading-invariant)."""
    px = img.reshape(-1, 3).astype(float)
    total = px.sum(axis=1)
    target = np.asarray(rgb, dtype=float) / max(sum(rgb), 1)
    lit = total > 60  # ignore near-black pixels, whose chromaticity is noise
    chroma = px[lit] / total[lit, None]
    return int(np.sum(np.abs(chroma - target).max(axis=1) < tol * target.max()))


def changed_fraction(a: np.ndarray, b: np.ndarray, threshold: int = 24) -> float:
    """Fraction of pixels whose largest channel difference exceeds ``threshold``."""
    diff = np.abs(a.astype(int) - b.astype(int)).max(axis=2)
    return float(np.mean(diff > threshold))
