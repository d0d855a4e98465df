"""The web device (a real web app in headless Chromium) and the device-backend registry.

The web tests run the small app in ``tests/sim/data/webapp`` from a localhost http.server and skip
when Chromium or playwright is absent; the registry and plug-in tests need neither.
"""

from __future__ import annotations

import functools
import http.server
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.errors import ConfigError
from robotest.sim.backends import PanelOnly, load_factory, make_device, resolve_backend
from robotest.sim.panel import PanelGeometry, PanelTruth, TruthWidget
from robotest.sim.profiles import DeviceProfile, load_profile
from robotest.sim.rig import SimRigConfig, build_sim_rig
from robotest.sim.web import CHROMIUM, WebDevice, app_origin, is_web_app_arg, url_allowed

WEBAPP = Path(__file__).parent / "data" / "webapp"
HEADER_BGR = (209, 91, 45)  # the app's header colour #2d5bd1


def _has_playwright() -> bool:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return False
    return True


needs_chromium = pytest.mark.skipif(
    not Path(CHROMIUM).exists() or not _has_playwright(),
    reason=f"the web device needs playwright and Chromium at {CHROMIUM}",
)


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: Any) -> None:
        pass


@pytest.fixture(scope="module")
def app_url() -> Iterator[str]:
    handler = functools.partial(_QuietHandler, directory=str(WEBAPP))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/index.html"
    server.shutdown()
    server.server_close()


@pytest.fixture
def device(app_url: str) -> Iterator[WebDevice]:
    dev = WebDevice(load_profile("phone-notch"), f"url:{app_url}", seed=3)
    yield dev
    dev.close()


def _widget(dev: WebDevice, widget_id: str) -> TruthWidget:
    return next(w for w in dev.truth().widgets if w.widget_id == widget_id)


def _centre(w: TruthWidget) -> tuple[float, float]:
    x0, y0, x1, y1 = w.box_px
    return (x0 + x1) / 2, (y0 + y1) / 2


def _tap(dev: WebDevice, xy: tuple[float, float], t_ns: int) -> None:
    """A stylus tap as the arm makes one: samples while pressed, then the lift."""
    for k in range(4):
        dev.touch(t_ns + k * 10_000_000, xy[0], xy[1], True)
    dev.touch(t_ns + 60_000_000, xy[0], xy[1], False)


# ---- pure helpers ------------------------------------------------------------------------------
def test_app_args_and_origins() -> None:
    assert is_web_app_arg("url:http://127.0.0.1:8000/")
    assert is_web_app_arg("https://example.org/app")
    assert not is_web_app_arg("notes")
    assert not is_web_app_arg("apps/notes.yaml")
    assert app_origin("http://127.0.0.1:8000/a/b.html#x") == "http://127.0.0.1:8000/"
    assert app_origin("file:///srv/app/index.html") == "file:///srv/app/"
    assert url_allowed("http://127.0.0.1:8000/other.html", "http://127.0.0.1:8000/")
    assert not url_allowed("http://127.0.0.1:8001/", "http://127.0.0.1:8000/")
    assert not url_allowed("file:///srv/other/x.html", "file:///srv/app/")
    with pytest.raises(ConfigError, match="must be http"):
        app_origin("ftp://host/x")


# ---- the web device ----------------------------------------------------------------------------
@needs_chromium
def test_page_renders_with_the_cutout_black(device: WebDevice) -> None:
    frame = device.render()
    w, h = device.profile.resolution_px
    assert frame.shape == (h, w, 3) and frame.dtype == np.uint8
    mask = device.profile.emitting_mask()
    assert not frame[~mask].any(), "cutout, corners and frame must emit no light"
    assert frame[mask].std() > 20, "the page must show content, not a flat panel"
    # the header's blue is drawn where the glass emits beside the notch
    assert tuple(int(v) for v in frame[60, 120]) == HEADER_BGR
    assert device.render() is frame, "without input or elapsed time the screenshot is reused"


@needs_chromium
def test_tap_on_a_button_changes_the_page(device: WebDevice) -> None:
    before = device.render().copy()
    count = _widget(device, "#count")
    assert count.touchable and count.operable
    _tap(device, _centre(count), 1_000_000_000)
    assert _widget(device, "#counter").text == "Taps: 1"
    after = device.render()
    x0, y0, x1, y1 = _widget(device, "#counter").box_px
    assert np.abs(after[y0:y1, x0:x1].astype(int) - before[y0:y1, x0:x1].astype(int)).max() > 100
    _tap(device, _centre(_widget(device, "#to-form")), 2_000_000_000)
    assert device.truth().screen_id == "/index.html#form"
    assert _widget(device, "#note").kind == "input"


@needs_chromium
def test_tap_in_the_cutout_does_nothing(device: WebDevice, app_url: str) -> None:
    sync = _widget(device, "#sync")
    assert not sync.visible and not sync.touchable, "the Sync button lies wholly under the notch"
    before = device.render().copy()
    _tap(device, _centre(sync), 1_000_000_000)
    assert _widget(device, "#sync-state").text == "Not synced"
    device.advance_to(2_000_000_000)  # past the refresh interval: a fresh screenshot
    assert np.array_equal(device.render(), before)
    # the same tap on a phone without a notch reaches the button
    plain = WebDevice(load_profile("phone-regular"), app_url)
    try:
        assert _widget(plain, "#sync").touchable
        _tap(plain, _centre(_widget(plain, "#sync")), 1_000_000_000)
        assert _widget(plain, "#sync-state").text == "Synced"
    finally:
        plain.close()


@needs_chromium
def test_navigation_away_from_the_app_is_blocked(device: WebDevice) -> None:
    _tap(device, _centre(_widget(device, "#leave")), 1_000_000_000)
    assert device.truth().screen_id == "/index.html"
    assert device.blocked_urls() == ["http://example.com/elsewhere"]
    # the app still works after the attempt
    _tap(device, _centre(_widget(device, "#count")), 2_000_000_000)
    assert _widget(device, "#counter").text == "Taps: 1"


@needs_chromium
def test_coverage_grows_with_interaction_and_crashes_are_logged(device: WebDevice) -> None:
    start = device.coverage()
    assert 0 < start.lines_covered < start.lines_total
    assert 0 < start.branches_covered < start.branches_total
    _tap(device, _centre(_widget(device, "#to-form")), 1_000_000_000)
    _tap(device, _centre(_widget(device, "#save")), 2_000_000_000)  # empty note: the error branch
    assert _widget(device, "#form-error").text == "Write a note or mark it urgent"
    _tap(device, _centre(_widget(device, "#form-back")), 3_000_000_000)
    _tap(device, _centre(_widget(device, "#crash")), 4_000_000_000)
    later = device.coverage()
    assert later.lines_covered > start.lines_covered
    assert later.branches_covered > start.branches_covered
    assert later.covered_ids > start.covered_ids
    assert later.lines_covered <= later.lines_total and later.branches_covered <= later.branches_total
    assert any(i.startswith("app.js:L") for i in later.covered_ids)
    assert device.crash_log() == ["Cannot read properties of null (reading 'join')"]
    assert not device.truth().crashed  # an uncaught exception does not kill the page


@needs_chromium
def test_drag_scrolls_and_long_press_does_not_click(device: WebDevice) -> None:
    count = _centre(_widget(device, "#count"))
    for k in range(60):  # held 600 ms without moving: a long press
        device.touch(1_000_000_000 + k * 10_000_000, count[0], count[1], True)
    device.touch(1_610_000_000, count[0], count[1], False)
    assert _widget(device, "#counter").text == "Taps: 0"
    title_top = _widget(device, "#home-title").box_px[1]
    for k in range(31):  # a 300 px upward drag from the middle of the page
        device.touch(3_000_000_000 + k * 10_000_000, 360.0, 1200.0 - 10 * k, True)
    device.touch(3_320_000_000, 360.0, 900.0, False)
    assert _widget(device, "#home-title").box_px[1] < title_top


@needs_chromium
def test_os_navigation_bar_goes_back_home_and_relaunches(device: WebDevice) -> None:
    h = device.profile.resolution_px[1]
    back, home = _widget(device, "nav.back"), _widget(device, "nav.home")
    assert back.box_px[1] >= h - device.profile.nav_bar_px and back.operable and back.touchable
    bar_top = h - device.profile.nav_bar_px
    under_bar = [w for w in device.truth().widgets if bar_top <= _centre(w)[1] < h and w.kind == "text"]
    assert under_bar and not any(w.touchable for w in under_bar), "the OS bar takes the touches under it"
    _tap(device, _centre(_widget(device, "#count")), 1_000_000_000)
    _tap(device, _centre(_widget(device, "#to-form")), 2_000_000_000)
    _tap(device, _centre(back), 3_000_000_000)
    assert device.truth().screen_id == "/index.html"
    _tap(device, _centre(home), 4_000_000_000)
    launcher = device.truth()
    assert launcher.screen_id == "launcher"
    icon = next(w for w in launcher.widgets if w.widget_id == "launcher.app")
    assert icon.text == "Web Notes"
    frame = device.render()
    x0, y0, x1, y1 = icon.box_px
    assert frame[y0:y1, x0:x1].std() > 20  # the icon is drawn on the wallpaper
    _tap(device, _centre(icon), 5_000_000_000)
    assert _widget(device, "#counter").text == "Taps: 1", "relaunching shows the page as it was"
    _tap(device, _centre(back), 6_000_000_000)  # back at the app's first page leaves it
    assert device.truth().screen_id == "launcher"


@needs_chromium
def test_sim_rig_runs_a_web_app(app_url: str) -> None:
    with build_sim_rig(SimRigConfig(app=f"url:{app_url}", dut="phone-notch", noise=0.0)) as rig:
        assert rig.truth.panel("dut").screen_id == "/index.html"
        count = next(w for w in rig.truth.panel("dut").widgets if w.widget_id == "#count")
        rig.monkey_injector("dut").gesture("tap", *_centre(count))
        texts = {w.widget_id: w.text for w in rig.truth.panel("dut").widgets}
        assert texts["#counter"] == "Taps: 1"
        assert rig.truth.coverage("dut").lines_covered > 0
        photo = rig.cameras["dut"].capture()
        assert photo.image.std() > 5


# ---- registry and plug-ins ---------------------------------------------------------------------
@dataclass
class StripedPanel:
    """A plug-in panel: vertical stripes; a touch paints the stripe under it white."""

    profile: DeviceProfile
    touches: list[tuple[float, float, bool]] = field(default_factory=list)

    @property
    def geometry(self) -> PanelGeometry:
        return self.profile.geometry

    def advance_to(self, now_ns: int) -> None:
        pass

    def render(self) -> NDArray[np.uint8]:
        w, h = self.profile.resolution_px
        img = np.zeros((h, w, 3), np.uint8)
        img[:, (np.arange(w) // 40) % 2 == 0] = (40, 160, 40)
        for x, _, down in self.touches:
            if down:
                img[:, int(x) // 40 * 40 : int(x) // 40 * 40 + 40] = 255
        return img

    def touch(self, stamp_ns: int, x_px: float, y_px: float, down: bool) -> None:
        self.touches.append((x_px, y_px, down))

    def truth(self) -> PanelTruth:
        return PanelTruth("stripes", (), False, False)


def striped_backend(
    profile: DeviceProfile, app_arg: str, theme: str, seed: int, start_ns: int
) -> StripedPanel:
    assert app_arg == "stripes"
    return StripedPanel(profile)


def test_backend_is_chosen_from_the_app_argument() -> None:
    assert resolve_backend("url:http://127.0.0.1:1/") is resolve_backend("x", "web")
    assert resolve_backend("notes") is resolve_backend("x", "app")
    assert resolve_backend("notes") is not resolve_backend("url:http://127.0.0.1:1/")


def test_plugin_factory_loads_by_module_path() -> None:
    factory = load_factory(f"{__name__}:striped_backend")
    assert factory is striped_backend
    device = make_device(factory, load_profile("hmi-7in"), "stripes", "light", 0, 0)
    assert isinstance(device, PanelOnly) and isinstance(device.panel, StripedPanel)
    assert device.coverage().lines_total == 0  # a bare panel measures no coverage
    device.inject_touch_event("double", 100.0, 50.0, at_ns=0)
    assert [d for _, _, d in device.panel.touches] == [True, False, True, False]


def test_plugin_backend_drives_a_sim_rig() -> None:
    config = SimRigConfig(
        app="stripes", dut="hmi-7in", device_backend=f"{__name__}:striped_backend", noise=0.0
    )
    with build_sim_rig(config) as rig:
        assert rig.truth.panel("dut").screen_id == "stripes"
        rig.monkey_injector("dut").gesture("tap", 20.0, 200.0)
        image = rig.truth.panel_image("dut")
        assert (image[:, :40] == 255).all(), "the tapped stripe turns white"
        assert (image[:, 40:80] == 0).all() and (image[:, 80:120] == (40, 160, 40)).all()
        assert rig.truth.crash_log("dut") == []


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("no_colon_here", "must be a registered name"),
        ("robotest.not_a_module:Factory", "cannot be imported"),
        ("robotest.sim.backends:NoSuchFactory", "has no 'NoSuchFactory'"),
        ("robotest.sim.web:CHROMIUM", "is not callable"),
    ],
)
def test_bad_plugin_specs_are_config_errors(spec: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        resolve_backend("anything", spec)


def test_plugin_with_the_wrong_geometry_is_rejected() -> None:
    def factory(profile: DeviceProfile, app_arg: str, theme: str, seed: int, start_ns: int) -> StripedPanel:
        return StripedPanel(load_profile("phone-regular"))

    with pytest.raises(ConfigError, match="geometry"):
        make_device(factory, load_profile("hmi-7in"), "stripes", "light", 0, 0)
