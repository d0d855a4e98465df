"""The HTML report renders in headless Chromium with its bug tables and evidence images."""

from __future__ import annotations

import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest

from robotest.analyzer.analysis import AnalyzeConfig, analyze_session
from tests.analyzer.conftest import write_compat_session

CHROMIUM = Path("/usr/bin/chromium")


@pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium (/usr/bin/chromium) is not installed")
def test_the_report_renders_with_bug_tables_and_images(tmp_path: Path) -> None:
    session = tmp_path / "compat.mcap"
    write_compat_session(session)
    report = tmp_path / "report"
    analyze_session(session, report, AnalyzeConfig())
    page = (report / "index.html").as_uri()
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--allow-file-access-from-files",
        "--virtual-time-budget=3000",
    ]
    dom = subprocess.run(
        [str(CHROMIUM), *flags, "--dump-dom", page], capture_output=True, text=True, timeout=60, check=True
    ).stdout
    assert 'id="crash-bugs"' in dom and 'id="compat-bugs"' in dom
    assert dom.count('class="evidence"') == 1 and dom.count('class="plot"') == 3
    shot = tmp_path / "page.png"
    subprocess.run(
        [str(CHROMIUM), *flags, "--window-size=1400,2400", f"--screenshot={shot}", page],
        capture_output=True,
        timeout=60,
        check=True,
    )
    image = cv2.imread(str(shot))
    assert image is not None and image.shape[:2] == (2400, 1400)
    # the evidence image (four phone screens, dark photo content) and the plots make the page far from
    # blank white: count the rows that hold picture content
    busy_rows = int(np.count_nonzero(image.std(axis=(1, 2)) > 20))
    assert busy_rows > 400
