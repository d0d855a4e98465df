"""``robotest devices ls`` / ``robotest apps ls|check|render``."""

from __future__ import annotations

from pathlib import Path

import cv2
import pytest
import yaml

from robotest.cli import main
from tests.sim.test_app_spec import MINIMAL


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = 0
    try:
        main(list(argv))
    except SystemExit as exc:
        code = int(exc.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_devices_ls_lists_every_bundled_profile(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "devices", "ls")
    assert code == 0
    for name in ("phone-notch", "phone-regular", "phone-punch-hole", "hmi-7in"):
        assert name in out
    assert "800x480" in out


def test_apps_ls_lists_every_bundled_app(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "apps", "ls")
    assert code == 0 and len(out.strip().splitlines()) >= 8 and "shopping" in out and "hmi" in out


def test_apps_check_accepts_a_user_file_and_reports_unreachable_screens(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(MINIMAL))
    code, out, _ = _run(capsys, "apps", "check", "--app", str(good))
    assert code == 1  # the minimal spec's crash needs count > 3, which nothing sets
    _, _, err = _run(capsys, "apps", "check", "--app", str(good))
    assert "untriggerable bugs ['c1']" in err
    fixed = {**MINIMAL, "crashes": [{"id": "c1", "screen": "home", "widget": "go", "when": 'user != ""'}]}
    good.write_text(yaml.safe_dump(fixed))
    code, out, _ = _run(capsys, "apps", "check", "--app", str(good))
    assert code == 0 and "screen second" in out and "bug    c1" in out


def test_apps_check_malformed_spec_is_one_line_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**MINIMAL, "start": "nowhere"}))
    code, _, err = _run(capsys, "apps", "check", "--app", str(bad))
    assert code == 1 and err.startswith("error: app spec") and "field start" in err and err.count("\n") == 1


def test_apps_render_writes_the_panel_image(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out_png = tmp_path / "panel.png"
    code, _, _ = _run(
        capsys,
        "apps",
        "render",
        "--app",
        "banking",
        "--device",
        "phone-notch",
        "--screen",
        "transfer",
        "-o",
        str(out_png),
    )
    assert code == 0
    img = cv2.imread(str(out_png))
    assert img is not None and img.shape == (1560, 720, 3)
    assert not img[50, 360].any()  # the notch is black
