"""A session written by robotest at schema version 1, kept as a file: every later robotest must
read it (it was made with ``write_session(path, session_entries(2))`` from this package's conftest)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from robotest.schema import SessionReader, check, topics
from robotest.schema.messages import Operation, SimTruth

GOLDEN_V1 = Path(__file__).parent / "data" / "session_v1.mcap"


def test_the_version_1_golden_session_still_reads_and_checks() -> None:
    assert check(GOLDEN_V1) == []
    with SessionReader(GOLDEN_V1) as reader:
        assert reader.metadata.schema_version == 1
        assert reader.metadata.devices == {"dut": "phone_notch", "ref": "phone_regular"}
        entries = list(reader.messages())
        assert [a.name for a in reader.attachments()] == ["rig.toml"]
    counts = Counter(e.topic for e in entries)
    assert counts[topics.ARM_COMMAND] == 4
    assert len(counts) == 12 and sum(counts.values()) == 26
    operation = next(e.record for e in entries if isinstance(e.record, Operation) and e.record.step == 1)
    assert (operation.kind, operation.text, operation.strategy_state) == ("input", "Ada", '{"visited": 1}')
    assert operation.target is not None and operation.target.id == "w_name"
    truth = next(e.record for e in entries if isinstance(e.record, SimTruth))
    assert truth.widgets[0].box_px == (72.0, 1248.0, 288.0, 1404.0)
