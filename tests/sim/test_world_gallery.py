"""The gallery page: images written, the page pointing at them, the rectified view matching the panel."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from robotest.sim.gallery import GalleryShot, rectify, render_gallery
from robotest.sim.rig import SimRigConfig, build_sim_rig


def test_the_gallery_writes_images_and_a_page_that_links_them(tmp_path: Path) -> None:
    shot = GalleryShot("one", "A phone", SimRigConfig(app="notes", dut="phone-regular", seed=6, noise=0.5))
    written = render_gallery(tmp_path / "img", tmp_path / "page.md", (shot,))
    page = (tmp_path / "page.md").read_text(encoding="utf-8")
    for path in written[:-1]:
        assert path.exists() and cv2.imread(str(path)) is not None
        assert f"img/{path.name}" in page
    assert "Screen corners in the photo" in page


def test_the_rectified_photo_looks_like_the_panel() -> None:
    with build_sim_rig(SimRigConfig(app="settings", dut="phone-regular", seed=9, noise=0.0)) as rig:
        rig.clock.advance_ns(2_000_000_000)
        photo = rig.cameras["dut"].capture().image
        truth = rig.truth.station("dut")
        panel = rig.truth.panel_image("dut")
    rectified = cv2.cvtColor(rectify(photo, truth, 390), cv2.COLOR_BGR2GRAY).astype(np.float32)
    reference = cv2.resize(
        cv2.cvtColor(panel, cv2.COLOR_BGR2GRAY),
        (rectified.shape[1], rectified.shape[0]),
        interpolation=cv2.INTER_AREA,
    ).astype(np.float32)
    correlation = float(np.corrcoef(rectified.ravel(), reference.ravel())[0, 1])
    assert correlation > 0.9
    # A wrong homography (shifted by 10 panel px) correlates clearly worse.
    shifted = np.roll(reference, 10, axis=1)
    assert float(np.corrcoef(rectified.ravel(), shifted.ravel())[0, 1]) < correlation - 0.05
