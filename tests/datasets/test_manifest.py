"""Dataset specs, session planning and the manifest file (no recording)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from robotest.datasets.make import device_classes, open_dataset
from robotest.datasets.manifest import (
    MANIFEST_NAME,
    DatasetSpec,
    Manifest,
    SessionEntry,
    find_datasets,
    plan_sessions,
    read_manifest,
    session_seed,
    totals,
    write_manifest,
)
from robotest.errors import ConfigError, DatasetError, ExploreError


def spec(**changes: object) -> DatasetSpec:
    base = DatasetSpec(
        "demo", ("shopping", "hmi"), ("phone-notch", "hmi-7in-framed"), ("random", "vtest"), 2,
        ("phone-regular", "hmi-7in"), steps=5,
    )  # fmt: skip
    return replace(base, **changes)  # type: ignore[arg-type]


def entry(session_id: str, status: str = "done", **fields: object) -> SessionEntry:
    values: dict[str, object] = {
        "session_id": session_id, "app": "shopping", "device": "phone-notch", "reference": None,
        "strategy": "random", "repeat": 0, "seed": 1, "budget": "5 steps",
        "path": f"sessions/{session_id}.mcap", "status": status,
    }  # fmt: skip
    values.update(fields)
    return SessionEntry(**values)  # type: ignore[arg-type]


def test_seed_is_a_stable_function_of_app_strategy_and_repeat() -> None:
    assert session_seed("shopping", "random", 0) == session_seed("shopping", "random", 0)
    seeds = {
        session_seed(a, s, r) for a in ("shopping", "notes") for s in ("random", "vtest") for r in range(5)
    }
    assert len(seeds) == 20
    assert all(0 <= s < 2**31 for s in seeds)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"steps": None}, "exactly one budget"),
        ({"duration_s": 60.0}, "exactly one budget"),
        ({"repeats": 0}, "--repeats"),
        ({"apps": ()}, "--apps"),
        ({"strategies": ("random", "random")}, "twice"),
        ({"name": "a/b"}, "plain directory name"),
        ({"steps": 0}, "--steps"),
    ],
)
def test_spec_validation_names_the_option(changes: dict[str, object], message: str) -> None:
    with pytest.raises(DatasetError, match=message):
        spec(**changes)


def test_plan_pairs_each_app_with_the_devices_of_its_class() -> None:
    s = spec()
    planned = plan_sessions(s, device_classes(s))
    assert len(planned) == 2 * 2 * 2  # apps x strategies x repeats, one device of each class
    by_app = {p.app: p for p in planned}
    assert (by_app["shopping"].device, by_app["shopping"].reference) == ("phone-notch", "phone-regular")
    assert (by_app["hmi"].device, by_app["hmi"].reference) == ("hmi-7in-framed", "hmi-7in")
    assert len({p.session_id for p in planned}) == len(planned)
    assert all(p.seed == session_seed(p.app, p.strategy, p.repeat) for p in planned)


def test_plan_without_a_device_of_the_apps_class_is_refused() -> None:
    s = spec(devices=("phone-notch",), references=())
    with pytest.raises(DatasetError, match="'hmi' is a hmi app"):
        plan_sessions(s, device_classes(s))


def test_unknown_names_fail_before_anything_runs() -> None:
    with pytest.raises(ExploreError, match="unknown strategy"):
        device_classes(spec(strategies=("nope",)))
    with pytest.raises(ConfigError):
        device_classes(spec(devices=("no-such-phone",)))


def test_manifest_round_trip_is_atomic(tmp_path: Path) -> None:
    manifest = Manifest(spec()).with_entry(entry("a", travel_mm=12.5)).with_entry(entry("b", "failed"))
    manifest = manifest.with_entry(entry("a", steps=5))  # replaces, does not duplicate
    write_manifest(tmp_path, manifest)
    assert [p.name for p in tmp_path.iterdir()] == [MANIFEST_NAME]  # no temporary file left behind
    back = read_manifest(tmp_path)
    assert back.spec == manifest.spec
    assert sorted(e.session_id for e in back.sessions) == ["a", "b"]
    assert back.entry("a") == entry("a", steps=5)
    assert [e.session_id for e in back.done()] == ["a"]
    assert totals(back.sessions)["sessions"] == 1


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{not json", "unreadable manifest"),
        ("[]", "JSON object"),
        ('{"format": 99, "spec": {}, "sessions": []}', "format 99"),
        ('{"format": 1, "spec": {"name": "x"}, "sessions": []}', "'spec' is malformed"),
    ],
)
def test_a_corrupt_manifest_is_a_dataset_error_naming_the_file(
    tmp_path: Path, text: str, message: str
) -> None:
    (tmp_path / MANIFEST_NAME).write_text(text)
    with pytest.raises(DatasetError, match=message) as info:
        read_manifest(tmp_path)
    assert str(tmp_path / MANIFEST_NAME) in str(info.value)


def test_a_bad_session_entry_is_refused(tmp_path: Path) -> None:
    data = Manifest(spec()).with_entry(entry("a")).to_dict()
    data["sessions"][0]["status"] = "half"
    (tmp_path / MANIFEST_NAME).write_text(json.dumps(data))
    with pytest.raises(DatasetError, match="status 'half'"):
        read_manifest(tmp_path)
    data["sessions"][0] = {**data["sessions"][0], "status": "done", "colour": "red"}
    (tmp_path / MANIFEST_NAME).write_text(json.dumps(data))
    with pytest.raises(DatasetError, match="unknown fields"):
        read_manifest(tmp_path)


def test_missing_manifest_says_how_to_make_one(tmp_path: Path) -> None:
    with pytest.raises(DatasetError, match="datasets make"):
        read_manifest(tmp_path)


def test_a_changed_spec_for_the_same_name_is_refused(tmp_path: Path) -> None:
    directory, _ = open_dataset(spec(), tmp_path)
    assert directory == tmp_path / "demo"
    assert open_dataset(spec(), tmp_path)[1].spec == spec()  # same spec: resumes
    with pytest.raises(DatasetError, match=r"repeats: 2 -> 3"):
        open_dataset(spec(repeats=3), tmp_path)


def test_find_datasets_lists_dataset_directories(tmp_path: Path) -> None:
    open_dataset(spec(), tmp_path)
    open_dataset(spec(name="other"), tmp_path)
    (tmp_path / "not-a-dataset").mkdir()
    assert find_datasets(tmp_path) == [tmp_path / "demo", tmp_path / "other"]
    assert find_datasets(tmp_path / "demo") == [tmp_path / "demo"]
    with pytest.raises(DatasetError, match="no such directory"):
        find_datasets(tmp_path / "missing")


def test_per_step_time_leaves_out_the_set_up() -> None:
    e = entry("a", steps=5, duration_wall_s=30.0, first_step_wall_s=14.0, cpu_s=20.0, first_step_cpu_s=8.0)
    assert e.per_step_s() == pytest.approx(4.0)
    assert e.per_step_s(cpu=True) == pytest.approx(3.0)
    assert entry("b", steps=1).per_step_s() is None
