"""``robotest calibrate arm``: measure the screen-to-desk map with the camera and the arm."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from robotest.arm.safety import SafetyEnvelope
from robotest.errors import ConfigError
from robotest.recorder.sim_rig import calibrate_sim_arm, calibrate_sim_camera
from robotest.sim.rig import SimRigConfig, build_sim_rig


def arm_command(
    output: Annotated[Path, typer.Option("-o", "--output", help="Arm calibration file to write (.yaml).")],
    rig: Annotated[str, typer.Option("--rig", help="Which rig: 'sim' (the simulated rig).")] = "sim",
    app: Annotated[
        str, typer.Option("--app", help="App on the device (bundled name or spec file).")
    ] = "notes",
    device: Annotated[
        str, typer.Option("--device", help="Device profile (bundled name or path).")
    ] = "phone-notch",
    seed: Annotated[int, typer.Option("--seed", help="Seed of the simulated desk layout.")] = 0,
    theme: Annotated[
        str, typer.Option("--theme", help="UI theme on the simulated device: light or dark.")
    ] = "light",
) -> None:
    """Move the stylus over a grid around the device, find its tip in the photos, and solve the map
    from screen coordinates to the arm's desk millimetres; prints the fit's residual."""
    if rig != "sim":
        raise ConfigError(
            f"--rig {rig!r}: only the simulated rig ('sim') can be calibrated from the command line yet; "
            "on hardware, the recorder calibrates the arm from the rig file at session start"
        )
    if theme not in ("light", "dark"):
        raise ConfigError(f"--theme must be 'light' or 'dark', got {theme!r}")
    with build_sim_rig(SimRigConfig(app=app, dut=device, seed=seed, theme=theme)) as sim:  # type: ignore[arg-type]
        camera_calibration = calibrate_sim_camera(sim, "dut")
        result = calibrate_sim_arm(sim, "dut", camera_calibration, SafetyEnvelope())
    result.save(output)
    width, height = result.screen_map.scale_mm
    typer.echo(
        f"arm calibrated from {len(result.points)} points ({result.rejected} rejected): RMS residual "
        f"{result.residual_mm:.3f} mm, worst {result.max_residual_mm:.3f} mm, corner uncertainty "
        f"{result.corner_sigma_mm:.3f} mm; screen {width:.1f} x {height:.1f} mm at "
        f"{result.screen_map.deflection_deg:.1f}° -> {output}"
    )
