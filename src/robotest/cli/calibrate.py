"""``robotest calibrate camera``: Zhang calibration from a directory of chessboard photos."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from robotest.perception.calibration import MIN_USABLE_VIEWS, calibrate_camera, load_images

app = typer.Typer(name="calibrate", help="Calibrate the camera (and, later, the arm).", no_args_is_help=True)


def _pattern(value: str) -> tuple[int, int]:
    try:
        cols, rows = (int(v) for v in value.lower().split("x"))
    except ValueError as err:
        raise typer.BadParameter(f"expected COLSxROWS inner corners like 9x6, got {value!r}") from err
    return cols, rows


@app.command("camera")
def camera(
    images: Annotated[Path, typer.Option("--images", help="Directory of chessboard photos (png/jpg).")],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Calibration file to write (.yaml or .json).")
    ],
    pattern: Annotated[str, typer.Option("--pattern", help="Inner corners of the board, COLSxROWS.")] = "9x6",
    square_mm: Annotated[
        float, typer.Option("--square-mm", help="Side of one chessboard square in mm.")
    ] = 25.0,
    min_views: Annotated[int, typer.Option("--min-views", help="Usable views required.")] = MIN_USABLE_VIEWS,
) -> None:
    """Compute the camera intrinsics and lens distortion from chessboard photos."""
    calibration = calibrate_camera(load_images(images), _pattern(pattern), square_mm, min_views)
    calibration.save(output)
    fx, fy = calibration.camera_matrix[0][0], calibration.camera_matrix[1][1]
    typer.echo(
        f"calibrated from {calibration.views_used} views: fx={fx:.1f} fy={fy:.1f} px, "
        f"RMS reprojection error {calibration.rms_px:.3f} px, {calibration.image_size[0]}x"
        f"{calibration.image_size[1]} -> {output}"
    )
