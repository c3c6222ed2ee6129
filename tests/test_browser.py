"""What a person sees, checked in a real browser: a run's report.html and replay.html in headless Chromium.

No console errors, no network request (the files are self-contained), and a replay canvas that is not
blank (pixel variance) and moves (frames at two times differ). Screenshots are kept in
``test-artifacts/browser/`` for a person to look at. Skipped, with the reason, where Chromium is not
installed (``apt-get install chromium``; ``.ci/run`` installs it where it can).
"""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts" / "browser"
CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)
# Headless Chromium renders Meshcat's WebGL here with SwiftShader (with --disable-gpu it is blank).
FLAGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--window-size=1200,800", "--hide-scrollbars", "--enable-logging=stderr", "--v=0",
         # the browser's own traffic (time, spell-check dictionaries, updates) off: what is left is the page's
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
         "--disable-default-apps", "--disable-domain-reliability", "--disable-client-side-phishing-detection",
         "--disable-features=SpellCheck,Translate,OptimizationHints,MediaRouter,NetworkTimeServiceQuerying"]

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt-get install chromium)")]


def _open(page: Path, shot: Path, tmp_path: Path, virtual_ms: int) -> tuple[str, list[str]]:
    """Load ``page``, let ``virtual_ms`` of page time pass, screenshot it; returns (console log, network URLs)."""
    netlog = tmp_path / f"{shot.stem}.netlog.json"
    proc = subprocess.run([CHROMIUM, *FLAGS, f"--virtual-time-budget={virtual_ms}", f"--screenshot={shot}",
                           f"--log-net-log={netlog}", f"--user-data-dir={tmp_path / 'profile'}", page.as_uri()],
                          capture_output=True, text=True, timeout=180)
    assert shot.is_file(), proc.stderr[-2000:]
    return proc.stderr, page_requests(netlog)


def page_requests(netlog: Path) -> list[str]:
    """The URLs the page itself requested (Chromium's net log: requests with an origin as initiator; the
    browser's own traffic, such as its clock and update checks, has 'not an origin')."""
    text = netlog.read_text() if netlog.is_file() else ""
    if not text.strip():
        return []
    log = json.loads(text if text.rstrip().endswith("}") else text.rstrip().rstrip(",") + "]}")
    start = log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
    return [e["params"]["url"] for e in log["events"]
            if e["type"] == start and (e.get("params") or {}).get("initiator", "not an origin") != "not an origin"]


def test_the_network_check_sees_a_page_that_loads_from_the_network(tmp_path):
    page = tmp_path / "page.html"
    page.write_text('<html><body><img src="https://example.com/x.png"></body></html>')
    _, urls = _open(page, tmp_path / "page.png", tmp_path, 500)
    assert urls == ["https://example.com/x.png"]


def _console_errors(log: str) -> list[str]:
    return [line for line in log.splitlines() if "CONSOLE" in line and ("Error" in line or "Uncaught" in line)]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from smors_drake.cli import main

    out = tmp_path_factory.mktemp("browser") / "run"
    assert main(["simulate", str(ROOT / "diagrams" / "jump_efficient.yaml"), "--out", str(out),
                 "--duration", "1.5"]) == 0
    return out


def test_report_and_replay_in_a_real_browser(run_dir, tmp_path):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    report_log, report_urls = _open(run_dir / "report.html", ARTIFACTS / "report.png", tmp_path, 2000)
    assert not _console_errors(report_log), _console_errors(report_log)
    assert not report_urls, report_urls
    frames = []
    for ms in (600, 2500):
        log, urls = _open(run_dir / "replay.html", ARTIFACTS / f"replay_{ms}ms.png", tmp_path, ms)
        assert not _console_errors(log), _console_errors(log)
        assert not urls, urls
        import matplotlib.image

        frames.append(matplotlib.image.imread(ARTIFACTS / f"replay_{ms}ms.png")[..., :3])
    for image in frames:  # the WebGL canvas drew a scene: far from one flat colour
        assert float(np.std(image)) > 0.05
        assert len(np.unique((image * 32).astype(int).reshape(-1, 3), axis=0)) > 50
    assert float(np.abs(frames[0] - frames[1]).mean()) > 1e-3  # the animation plays


def test_the_replay_explains_itself(run_dir, tmp_path):
    """Issue #26: the replay was titled "Drake MeshCat", had no legend, no time and its playback hidden behind
    "Open Controls". Its page now has the run's title, a legend of what it draws, and a visible time that
    advances as it plays (read from the DOM after page time has passed); the report says what it shows."""
    import re

    dom = {}
    for ms in (300, 600, 900):
        proc = subprocess.run([CHROMIUM, *FLAGS, f"--virtual-time-budget={ms}", "--dump-dom",
                               f"--user-data-dir={tmp_path / 'profile'}", (run_dir / "replay.html").as_uri()],
                              capture_output=True, text=True, timeout=180)
        dom[ms] = proc.stdout
    page = dom[900]
    assert "<title>SMORS replay: jump_efficient</title>" in page
    for drawn in ("the reference path (blue line)", "the hub's path (grey line)", "red arrow, 2 cm per N",
                  "constant-curvature arc (orange)"):
        assert drawn in page.replace("&#x27;", "'"), drawn
    times = [float(re.search(r'id="smors-time">t = ([0-9.]+) s / 1.50 s<', dom[ms]).group(1)) for ms in dom]
    assert len(set(times)) >= 2 and all(0.0 <= t <= 1.5 for t in times), times  # playing; the readout follows
    report = (run_dir / "report.html").read_text()
    assert "It shows the vehicle" in report and "a time slider and the time" in report
