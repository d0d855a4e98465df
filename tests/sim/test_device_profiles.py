from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from robotest.errors import ConfigError
from robotest.sim.profiles import bundled_profiles, load_profile


def test_bundled_profiles_include_the_compatibility_pair_and_the_hmi() -> None:
    names = bundled_profiles()
    for required in ("phone-notch", "phone-regular", "phone-punch-hole", "hmi-7in"):
        assert required in names
    notch, regular = load_profile("phone-notch"), load_profile("phone-regular")
    assert notch.resolution_px == regular.resolution_px == (720, 1560)
    assert notch.size_mm == regular.size_mm
    assert notch.cutout.kind == "notch" and regular.cutout.kind == "none"
    hmi = load_profile("hmi-7in")
    assert hmi.resolution_px == (800, 480) and hmi.device_class == "hmi"
    assert hmi.latency.median_s > regular.latency.median_s


def test_emitting_mask_removes_cutout_and_corners() -> None:
    notch = load_profile("phone-notch").emitting_mask()
    regular = load_profile("phone-regular").emitting_mask()
    assert not notch[50, 360] and regular[50, 360]  # the notch
    assert not regular[0, 0] and not regular[1559, 719]  # rounded corners
    assert regular[780, 360]
    framed = load_profile("hmi-7in-framed").emitting_mask()
    assert not framed[240, 790] and framed[240, 700]


def test_latency_samples_stay_in_the_clip_range() -> None:
    import numpy as np

    lat = load_profile("hmi-7in").latency
    rng = np.random.default_rng(3)
    samples = [lat.sample_ns(rng) for _ in range(2000)]
    assert min(samples) >= 100_000_000 and max(samples) <= 8_000_000_000
    assert abs(sorted(samples)[1000] / 1e9 - lat.median_s) < 0.1


def _write(tmp_path: Path, **changes: object) -> Path:
    raw = yaml.safe_load(Path(load_profile("phone-regular").source).read_text())
    raw.update(changes)
    path = tmp_path / "custom.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def test_user_profile_file_loads(tmp_path: Path) -> None:
    profile = load_profile(_write(tmp_path, name="my-phone"))
    assert profile.name == "my-phone" and profile.source.endswith("custom.yaml")


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"resolution_px": [720]}, "resolution_px"),
        ({"size_mm": "wide"}, "size_mm"),
        ({"cutout": {"kind": "hexagon", "width_px": 10, "height_px": 10}}, "cutout.kind"),
        ({"latency": {"median_s": 0.05, "sigma": 0.3}}, "latency"),
        ({"animation_s": 9.0}, "animation_s"),
        ({"status_bar_px": True}, "status_bar_px"),
        ({"frame_overlap_px": [0, "x", 0, 0]}, "frame_overlap_px"),
        ({"name": 7}, "name"),
        ({"corner_radius": 3}, "corner_radius"),
        ({"latency": {"median_s": "slow", "sigma": 0.3}}, "latency.median_s"),
    ],
)
def test_malformed_profile_names_file_and_field(
    tmp_path: Path, changes: dict[str, object], field: str
) -> None:
    with pytest.raises(ConfigError) as err:
        load_profile(_write(tmp_path, **changes))
    assert "custom.yaml" in str(err.value) and field in str(err.value)


def test_unknown_profile_lists_bundled_ones() -> None:
    with pytest.raises(ConfigError, match="phone-notch"):
        load_profile("no-such-phone")


def test_waterdrop_and_punch_hole_cutouts_hide_their_shapes(tmp_path: Path) -> None:
    drop = load_profile(
        _write(tmp_path, cutout={"kind": "waterdrop", "width_px": 60, "height_px": 50, "center_x_px": 360})
    ).emitting_mask()
    assert not drop[5, 360] and not drop[45, 360] and not drop[30, 340]
    assert drop[5, 300] and drop[60, 360]
    hole = load_profile("phone-punch-hole")
    mask = hole.emitting_mask()
    cy = hole.cutout.top_px + hole.cutout.width_px // 2
    assert not mask[cy, 360] and mask[cy, 360 + hole.cutout.width_px] and mask[cy + hole.cutout.width_px, 360]
