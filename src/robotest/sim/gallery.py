"""What the simulated rig looks like: photos of bundled devices and apps beside the rectified truth.

``robotest sim gallery --out docs/img`` renders a few rigs, writes their photos (the decoded JPEG a
recorder would get), the photo rectified with the simulator's truth next to what the panel emitted,
a calibration photo, and regenerates ``docs/simulated-rig.md`` around them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import cv2
import numpy as np
import typer

from robotest.errors import ConfigError
from robotest.geometry import DeskPoint
from robotest.sim.camera_model import ImageU8
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig
from robotest.sim.scene import PlacementOptions
from robotest.sim.world import StationTruth


@dataclass(frozen=True, slots=True)
class GalleryShot:
    """One gallery entry: a rig configuration and what to show."""

    name: str
    caption: str
    config: SimRigConfig
    stylus_over_screen: bool = False


GALLERY: tuple[GalleryShot, ...] = (
    GalleryShot(
        "shopping-notch",
        "Shopping app on `phone-notch` (light theme), arm parked beside it",
        SimRigConfig(app="shopping", dut="phone-notch", ref="phone-regular", seed=3),
    ),
    GalleryShot(
        "music-regular-dark",
        "Music player on `phone-regular`, dark theme, stylus over the screen",
        SimRigConfig(app="music", dut="phone-regular", theme="dark", seed=11),
        stylus_over_screen=True,
    ),
    GalleryShot(
        "diet-punch-hole",
        "Diet assistant on `phone-punch-hole`, a bad-day webcam (noise 2)",
        SimRigConfig(app="diet", dut="phone-punch-hole", seed=5, noise=2.0),
    ),
    GalleryShot(
        "hmi-panel",
        "LVGL-style machine HMI on the 7-inch 800x480 `hmi-7in` panel",
        SimRigConfig(app="hmi", dut="hmi-7in", seed=2),
    ),
    GalleryShot(
        "free-yaw-1080p",
        "Perception benchmark layout: any yaw, 1920x1080",
        SimRigConfig(
            app="settings",
            dut="phone-regular",
            seed=8,
            resolution=(1920, 1080),
            placement=PlacementOptions(mode="free"),
        ),
    ),
)

_PANEL_VIEW_HEIGHT = 480


def rectify(photo: ImageU8, truth: StationTruth, height_px: int) -> ImageU8:
    """The screen cut out of ``photo`` with the true lens and homography (what perception aims for)."""
    k, dist = truth.intrinsics.matrix(), truth.intrinsics.dist_coeffs()
    undistorted = cv2.undistort(photo, k, dist)
    w, h = truth.panel_frame.geometry.resolution_px
    scale = height_px / h
    out_size = (round(w * scale), height_px)
    # Output pixel centre → continuous panel px → undistorted photo px.
    out_to_panel = np.array([[1 / scale, 0, 0.5 / scale], [0, 1 / scale, 0.5 / scale], [0, 0, 1.0]])
    warp = truth.panel_to_undistorted @ out_to_panel
    rectified = cv2.warpPerspective(
        undistorted, warp, out_size, flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
    )
    return np.asarray(rectified, dtype=np.uint8)


def _side_by_side(left: ImageU8, right: ImageU8, gap_px: int = 12) -> ImageU8:
    h = max(left.shape[0], right.shape[0])
    canvas = np.full((h, left.shape[1] + gap_px + right.shape[1], 3), 255, np.uint8)
    canvas[: left.shape[0], : left.shape[1]] = left
    canvas[: right.shape[0], left.shape[1] + gap_px :] = right
    return canvas


def _hover_over_screen(rig: SimRig) -> None:
    """Bring the stylus 12 mm above the screen centre (through the arm, like a session would)."""
    frame = rig.truth.station("dut").panel_frame
    w, h = frame.geometry.resolution_px
    centre = frame.panel_to_desk(w / 2, h * 0.6)
    rig.arm.move_to(DeskPoint(centre.x, centre.y, centre.z + 12.0), 120.0)


def _write(path: Path, image: ImageU8) -> None:
    params = [cv2.IMWRITE_JPEG_QUALITY, 90] if path.suffix == ".jpg" else []
    if not cv2.imwrite(str(path), image, params):
        raise ConfigError(f"could not write {path}; check that the directory is writable")


def render_gallery(out_dir: Path, doc_path: Path, shots: tuple[GalleryShot, ...] = GALLERY) -> list[Path]:
    """Render every shot into ``out_dir`` and write the page ``doc_path`` that shows them."""
    out_dir.mkdir(parents=True, exist_ok=True)
    rel = Path(os.path.relpath(out_dir, doc_path.parent))
    written: list[Path] = []
    sections: list[str] = []
    for shot in shots:
        with build_sim_rig(shot.config) as rig:
            if shot.stylus_over_screen:
                _hover_over_screen(rig)
            rig.clock.advance_ns(2_000_000_000)  # let the app settle after launch
            photo = rig.cameras["dut"].capture().image
            truth = rig.truth.station("dut")
            panel = rig.truth.panel_image("dut")
        scale = _PANEL_VIEW_HEIGHT / panel.shape[0]
        panel_view = cv2.resize(
            panel, (round(panel.shape[1] * scale), _PANEL_VIEW_HEIGHT), interpolation=cv2.INTER_AREA
        )
        truth_view = _side_by_side(
            rectify(photo, truth, _PANEL_VIEW_HEIGHT), np.asarray(panel_view, np.uint8)
        )
        photo_path, truth_path = out_dir / f"{shot.name}-photo.jpg", out_dir / f"{shot.name}-rectified.jpg"
        _write(photo_path, photo)
        _write(truth_path, truth_view)
        written += [photo_path, truth_path]
        corners = ", ".join(f"({x:.1f}, {y:.1f})" for x, y in truth.corners_distorted_px)
        placement = truth.panel_frame.placement
        sections.append(
            f"### {shot.caption}\n\n"
            f"![photo]({rel / photo_path.name})\n\n"
            f"![rectified truth and panel]({rel / truth_path.name})\n\n"
            f"Config: app `{shot.config.app}`, device `{shot.config.dut}`, theme `{shot.config.theme}`, "
            f"seed {shot.config.seed}, {shot.config.resolution[0]}x{shot.config.resolution[1]}, "
            f"noise {shot.config.noise:g}. "
            f"Device at ({placement.centre.x:.0f}, {placement.centre.y:.0f}) mm, "
            f"yaw {placement.yaw_deg:.1f}°, tilt {placement.tilt_deg:.1f}°. "
            f"Screen corners in the photo (TL, TR, BR, BL, px): {corners}.\n"
        )
    with build_sim_rig(SimRigConfig(app="shopping", dut="phone-regular", seed=1)) as rig:
        board_path = out_dir / "chessboard.jpg"
        _write(board_path, rig.calibration_photos("dut", count=1)[0].image)
        written.append(board_path)
    doc_path.parent.mkdir(parents=True, exist_ok=True)
    doc_path.write_text(_page(sections, rel / board_path.name), encoding="utf-8")
    written.append(doc_path)
    return written


def _page(sections: list[str], board: Path) -> str:
    return (
        "# The simulated rig\n\n"
        "<!-- Generated by `robotest sim gallery --out docs/img`; "
        "edit src/robotest/sim/gallery.py, not this file. -->\n\n"
        "With no hardware, every robotest command runs on a simulated rig: virtual devices running "
        "declarative apps, lying on a desk under a webcam, touched by a simulated 4-DOF arm. It sits behind "
        "the same `Camera` and `Arm` interfaces as the real hardware, and the recorder only ever gets "
        "photos and the arm's own state; the simulator's truth is a separate object used for evaluation "
        "and `/sim` logging.\n\n"
        "## What a photo goes through\n\n"
        "- **Scene** (`robotest.sim.scene`): the desk frame is the arm base frame (x forward, y left, z up, "
        "mm). Each device lies at a seeded pose — screen centre, yaw, a small tilt — inside the arm's reach "
        '(`mode="reachable"`, recording sessions) or anywhere at any yaw (`mode="free"`, the perception '
        "benchmark). One webcam per device role hangs 350 mm or more above the desk (clear of the arm's "
        "elbow), tilted a few degrees, rolled a little. The desk is wood grain or a fabric mat with decoys: "
        "paper sheets with printed lines, notebooks, sticky notes, and always a dark screen-like slab; a "
        "neighbouring device shows up with its screen off.\n"
        "- **Camera model** (`robotest.sim.camera_model`): pinhole intrinsics of a 1080p-class webcam "
        "(about 70° field of view, varying per unit) with radial/tangential distortion (k1, k2, p1, p2, k3). "
        "The photo is composed in an undistorted canvas — the panel image warped by the homography "
        "panel px → photo px computed from the 3D pose, over the static desk and device bodies — and then "
        "resampled through the lens with one precomputed `cv2.remap`.\n"
        "- **Emissive screen and optics**: panel light with gain, gamma, colour cast and a black level "
        "(ambient light on the glass), a soft specular glare blob on the glass, vignetting, defocus blur, an "
        "occasional shake (motion blur), Gaussian sensor noise, and a JPEG round trip: the recorder gets a "
        "decoded JPEG, like from a real webcam. `noise` scales all of it (0 = clean, 2 = a bad day).\n"
        "- **The arm and stylus** are drawn as shaded links projected from the current joint angles; they "
        "occlude the screen when over it.\n"
        "- **Touches**: stylus-tip samples from the arm become touches when the tip is at the glass inside "
        "the active area, at the panel pixel under the tip (the device's placement transform).\n"
        "- **Time**: everything runs on the simulated clock; a photo costs its exposure (33 ms).\n\n"
        "## Truth available for evaluation\n\n"
        "`rig.truth.station(role)` gives the screen corners in the photo (distorted and undistorted), the "
        "homography panel px → undistorted photo px, the true intrinsics and camera pose, the desk mm ↔ "
        "panel px transform, and the panel's widgets. `rig.calibration_photos(role)` photographs a "
        "chessboard held at varied poses through the same lens, so a Zhang calibration can be checked "
        "against the true intrinsics.\n\n"
        "## Gallery\n\n"
        "Each entry: the photo as the recorder receives it; below, the same photo rectified with the true "
        "lens and homography (left) beside what the panel emitted (right).\n\n"
        + "\n".join(sections)
        + f"\n### A calibration photo\n\n![chessboard]({board})\n"
    )


app = typer.Typer(help="The simulated rig.", no_args_is_help=True)


@app.command("gallery")
def gallery_command(
    out: Annotated[Path, typer.Option("--out", help="Directory for the images.")] = Path("docs/img"),
    doc: Annotated[Path, typer.Option("--doc", help="The page to (re)write.")] = Path(
        "docs/simulated-rig.md"
    ),
) -> None:
    """Render simulated photos beside the rectified truth and write the page that shows them."""
    for path in render_gallery(out, doc):
        typer.echo(str(path))
