"""Every bundled app meets the spec's requirements and every screen and bug is reachable on a device."""

from __future__ import annotations

import pytest

from robotest.sim.apps import bundled_apps, check_reachability, load_app
from robotest.sim.device import SimDevice
from robotest.sim.profiles import load_profile
from tests.sim.device_driver import Driver

APPS = bundled_apps()


def test_at_least_the_eight_paper_categories_are_bundled() -> None:
    assert {"shopping", "music", "diet", "notes", "settings", "city", "banking", "hmi"} <= set(APPS)


@pytest.mark.parametrize("name", APPS)
def test_bundled_app_is_rich_enough(name: str) -> None:
    spec = load_app(name)
    assert len(spec.screens) >= 6
    assert len(spec.line_ids) + len(spec.branch_ids) >= 100
    assert len(spec.crashes) >= 2
    widgets = [w for s in spec.screens for w in s.widgets]
    kinds = {w.kind for w in widgets}
    assert "list" in kinds and {"text", "image"} <= kinds
    assert any(w.kind == "text" and not w.operable for w in widgets)
    assert any(w.kind == "image" and not w.operable for w in widgets)
    guards = [w.action for w in widgets if w.action is not None and w.action.guard is not None]
    assert guards, "some code units must need a sequence (a guard over earlier inputs)"


@pytest.mark.parametrize("name", APPS)
def test_every_screen_reachable_and_every_bug_triggerable_by_the_spec(name: str) -> None:
    report = check_reachability(load_app(name))
    assert report.unreachable_screens == () and report.untriggerable_bugs == ()
    assert report.ok


def _reference_profile(name: str) -> str:
    return "hmi-7in" if load_app(name).device_class == "hmi" else "phone-regular"


@pytest.mark.parametrize("name", APPS)
def test_reachability_paths_work_on_a_device_through_stylus_traces(name: str) -> None:
    spec = load_app(name)
    report = check_reachability(spec)
    profile = load_profile(_reference_profile(name))
    for target, path in [*report.screen_paths.items(), *report.bug_paths.items()]:
        device = SimDevice(profile, spec, seed=7)
        driver = Driver(device)
        for step in path:
            driver.step(step)
        if target in report.bug_paths:
            bug_ids = [b.id for b in spec.crashes]
            expected = "crash_dialog" if target in bug_ids else spec.screen(path[-1].screen).id
            assert device.crash_log() == [target]
            assert device.truth().screen_id in (expected, "anr_dialog")
        else:
            assert device.truth().screen_id == target


@pytest.mark.parametrize("name", [n for n in APPS if load_app(n).device_class == "phone"])
def test_phone_app_has_a_widget_hidden_by_the_notch_only(name: str) -> None:
    spec = load_app(name)
    hidden = {}
    for profile in ("phone-notch", "phone-regular"):
        device = SimDevice(load_profile(profile), spec)
        hidden[profile] = {w.widget_id for w in device.truth().widgets if w.operable and not w.visible}
    assert hidden["phone-notch"] and not hidden["phone-regular"]


def test_hmi_has_machine_data_that_is_not_operable() -> None:
    device = SimDevice(load_profile("hmi-7in"), load_app("hmi"))
    data = [w for w in device.truth().widgets if w.kind == "text" and not w.operable]
    assert any("bar" in w.text for w in data) and any("temp" in w.text for w in data)
    assert any(w.kind == "switch" and w.operable for w in device.truth().widgets)
