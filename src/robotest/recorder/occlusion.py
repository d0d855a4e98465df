"""Whether the arm hides the screen from its camera, from the arm's own joint state.

The screen's four corners are seen in the photo (screen recognition) and known on the desk (the
arm-to-screen calibration), which is enough to solve the camera's pose in the arm's frame
(``solvePnP`` on four coplanar points). The arm's links, from its forward kinematics, then project
into the photo, and a resting pose for the next photo can be chosen that keeps them off the screen.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.arm.screen_map import SCREEN_CORNERS, ScreenToDesk
from robotest.geometry import DeskPoint
from robotest.perception.calibration import CameraCalibration
from robotest.perception.types import ScreenDetection

# Keep the links' centre lines this far off the screen: the half-width of a desktop arm's links (the
# uArm's forearm is about 40 mm across) plus a clearance, projected at the link's distance from the lens.
LINK_HALF_WIDTH_MM = 22.0 + 8.0
SAMPLES_PER_LINK = 16


@dataclass(frozen=True)
class CameraView:
    """The camera's pose in the arm's frame, and the screen's outline in its (undistorted) photos."""

    rvec: NDArray[np.float64]
    tvec: NDArray[np.float64]
    camera_matrix: NDArray[np.float64]
    screen_outline: NDArray[np.float32]  # 4x2, undistorted px

    @staticmethod
    def solve(
        detection: ScreenDetection, screen_map: ScreenToDesk, calibration: CameraCalibration
    ) -> CameraView | None:
        if not detection.found:
            return None
        desk = np.array(
            [[p.x, p.y, p.z] for p in (screen_map.to_desk(c) for c in SCREEN_CORNERS)], dtype=np.float64
        )
        image = np.asarray(detection.corners_px, dtype=np.float64)
        ok, rvec, tvec = cv2.solvePnP(desk, image, calibration.k, None, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            return None
        return CameraView(
            np.asarray(rvec, np.float64),
            np.asarray(tvec, np.float64),
            calibration.k,
            image.astype(np.float32),
        )

    def hides_screen(self, links: Sequence[DeskPoint]) -> bool:
        """Whether any link between consecutive ``links`` points covers part of the screen."""
        ends = np.array([[p.x, p.y, p.z] for p in links], dtype=np.float64)
        t = np.linspace(0.0, 1.0, SAMPLES_PER_LINK)[:, None]
        samples = np.vstack([a + (b - a) * t for a, b in itertools.pairwise(ends)])
        rotation, _ = cv2.Rodrigues(self.rvec)
        depth = (samples @ rotation.T + self.tvec.reshape(1, 3))[:, 2]
        px, _ = cv2.projectPoints(samples, self.rvec, self.tvec, self.camera_matrix, None)
        focal = float(self.camera_matrix[0, 0])
        for (x, y), z in zip(px.reshape(-1, 2), depth, strict=True):
            if z <= 1.0:  # at or behind the lens: not in the picture
                continue
            margin = focal * LINK_HALF_WIDTH_MM / float(z)
            if cv2.pointPolygonTest(self.screen_outline, (float(x), float(y)), True) > -margin:
                return True
        return False
