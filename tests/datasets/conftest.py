"""A small real dataset, recorded once for the dataset tests (the cheap VTest baseline: its gantry
needs no arm calibration)."""

from __future__ import annotations

from pathlib import Path

import pytest

from robotest.datasets.make import MakeProgress, make_dataset
from robotest.datasets.manifest import DatasetSpec, Manifest

STEPS = 3


@pytest.fixture(scope="session")
def small_dataset(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Manifest, list[MakeProgress]]:
    spec = DatasetSpec("small", ("shopping",), ("phone-notch",), ("vtest",), 2, steps=STEPS)
    seen: list[MakeProgress] = []
    directory, manifest = make_dataset(spec, tmp_path_factory.mktemp("datasets"), 2, seen.append)
    return directory, manifest, seen
