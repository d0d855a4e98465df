"""``robotest devices ...`` and ``robotest apps ...``: the simulated devices and apps."""

from __future__ import annotations

from pathlib import Path

import cv2
import typer

from robotest.errors import ConfigError
from robotest.sim.apps import bundled_apps, check_reachability, load_app, state_after
from robotest.sim.device import SimDevice
from robotest.sim.profiles import bundled_profiles, load_profile

devices_app = typer.Typer(help="Simulated device profiles.", no_args_is_help=True)
apps_app = typer.Typer(help="Declarative simulated apps (see docs/app-spec.md).", no_args_is_help=True)


@devices_app.command("ls")
def devices_ls() -> None:
    """List the bundled device profiles."""
    for name in bundled_profiles():
        p = load_profile(name)
        w, h = p.resolution_px
        cut = p.cutout.kind if p.cutout.kind != "none" else "no cutout"
        typer.echo(
            f"{name:<18} {p.device_class:<6} {w}x{h} px  {p.size_mm[0]:.1f}x{p.size_mm[1]:.1f} mm  {cut:<10}"
            f" latency median {p.latency.median_s:.2f} s"
        )


@apps_app.command("ls")
def apps_ls() -> None:
    """List the bundled apps."""
    for name in bundled_apps():
        spec = load_app(name)
        units = len(spec.line_ids) + len(spec.branch_ids)
        typer.echo(
            f"{name:<10} {spec.title:<12} {spec.device_class:<6} {len(spec.screens)} screens"
            f"  {units} code units  {len(spec.crashes)} crash bugs"
        )


@apps_app.command("check")
def apps_check(
    app: str = typer.Option(..., "--app", help="Bundled app name or path to an app spec YAML file."),
) -> None:
    """Validate a spec and check every screen is reachable and every injected bug triggerable."""
    spec = load_app(app)
    report = check_reachability(spec)
    typer.echo(
        f"{spec.name}: {len(spec.screens)} screens, {len(spec.line_ids)} lines, {len(spec.branch_ids)}"
        f" branch outcomes, {len(spec.crashes)} crashes, {len(spec.freezes)} freezes;"
        f" {report.states_explored} states searched"
    )
    for screen, path in report.screen_paths.items():
        typer.echo(f"  screen {screen:<16} {len(path)} steps")
    for bug, path in report.bug_paths.items():
        typer.echo(f"  bug    {bug:<16} {len(path)} steps")
    if not report.ok:
        raise ConfigError(
            f"app spec {spec.source!r}: unreachable screens {list(report.unreachable_screens)},"
            f" untriggerable bugs {list(report.untriggerable_bugs)}: add actions that lead there"
        )


@apps_app.command("render")
def apps_render(
    app: str = typer.Option(..., "--app", help="Bundled app name or path to an app spec YAML file."),
    device: str = typer.Option("phone-regular", "--device", help="Device profile name or path."),
    theme: str = typer.Option("light", "--theme", help="light or dark."),
    screen: str = typer.Option("", "--screen", help="Screen to show (reached by its shortest path)."),
    out: Path = typer.Option(..., "-o", "--out", help="PNG file to write."),
) -> None:
    """Write what the panel shows (the emitted light, cutout black) to a PNG."""
    spec = load_app(app)
    sim = SimDevice(load_profile(device), spec, theme=theme)
    if screen:
        report = check_reachability(spec)
        if screen not in report.screen_paths:
            raise ConfigError(f"--screen {screen!r}: no such reachable screen in {spec.name!r}")
        sim.show_state(state_after(spec, report.screen_paths[screen]))
    if not cv2.imwrite(str(out), sim.render()):
        raise ConfigError(f"--out {str(out)!r}: cannot write a PNG there")
    typer.echo(f"wrote {out}")
