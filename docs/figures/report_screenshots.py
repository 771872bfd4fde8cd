"""Screenshots of report.html for the README: `python docs/figures/report_screenshots.py`.

Writes the paper's report (`smc-mm paper`) and a 3 x 3 sweep's report into a temporary
folder, opens them in headless Chromium (tests/browser.py) and saves report_paper.png and
report_sweep.png next to this file.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from browser import browser_page, next_frames  # noqa: E402

SWEEP = """
[sweep]
lambda = { logspace = [10.0, 100.0, 3] }
k = [10.0, 50.0, 100.0]
chunk = 9
keep = ["best", "worst"]
"""


def main() -> None:
    """Write both reports, open them and save the two screenshots."""
    exe = str(Path(sys.executable).parent / "smc-mm")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        text = (ROOT / "examples" / "paper_gain_map.toml").read_text(encoding="utf-8")
        text = text[: text.index("[sweep]")].replace("duration = 10.0", "duration = 1.0")
        (tmp / "sweep.toml").write_text(text.replace("transient = 1.0", "transient = 0.5") + SWEEP)
        subprocess.run([exe, "paper", "--out", tmp / "paper", "--quiet"], check=True)
        subprocess.run(
            [exe, "sweep", tmp / "sweep.toml", "--out", tmp / "sweep", "--quiet"], check=True
        )
        with browser_page() as page:
            page.set_viewport_size({"width": 1400, "height": 860})
            for name, t, case in (("paper", 0.3, 3), ("sweep", 0.2, 0)):
                page.goto((tmp / name / "report.html").as_uri())
                page.wait_for_function("() => window.smcReport && window.smcReport.ready")
                page.evaluate(f"() => {{ smcReport.loadCase({case}); smcReport.seek({t}); }}")
                next_frames(page, 5)
                if name == "paper":
                    page.screenshot(path=str(HERE / "report_paper.png"))
                else:
                    page.locator("section:has(#pareto)").screenshot(
                        path=str(HERE / "report_sweep.png")
                    )


if __name__ == "__main__":
    main()
