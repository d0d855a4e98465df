import pytest

from robotest.analyzer.params import PerceptionParams, known_keys, parse_params
from robotest.errors import ConfigError


def test_no_params_are_the_recorders_defaults() -> None:
    params = parse_params([])
    assert params == PerceptionParams()
    assert params.is_default and params.changed_fields() == {}


def test_params_set_typed_fields_of_each_section() -> None:
    params = parse_params(
        [
            "compare.cell_threshold=10",
            "ocr.min_confidence=0.7",
            "compare.grid=10,20",
            "screen.orientation=portrait",
            "widgets.closing_px=7",
        ]
    )
    assert params.compare.cell_threshold == 10.0
    assert params.compare.grid == (10, 20)
    assert params.ocr.min_confidence == 0.7
    assert params.screen.orientation == "portrait"
    assert params.widgets.closing_px == 7
    assert params.changed_fields() == {
        "screen.orientation": "portrait",
        "widgets.closing_px": 7,
        "ocr.min_confidence": 0.7,
        "compare.grid": (10, 20),
        "compare.cell_threshold": 10.0,
    }
    assert "screen.screen_size_mm" in known_keys()
    assert parse_params(["screen.screen_size_mm=64,139"]).screen.screen_size_mm == (64.0, 139.0)


@pytest.mark.parametrize(
    ("pair", "complaint"),
    [
        ("compare.cell_threshold", "section.field=value"),
        ("nothing=1", "section.field=value"),
        ("lens.k1=0.1", "unknown section 'lens'"),
        ("compare.speed=3", "has no field 'speed'"),
        ("compare.cell_threshold=fast", "is not a float"),
        ("compare.grid=1,2,3", "2 comma-separated values"),
        ("compare.cell_threshold=-1", "thresholds must be > 0"),  # the config's own validation
        ("screen.orientation=sideways", "orientation"),
    ],
)
def test_bad_params_name_what_is_wrong(pair: str, complaint: str) -> None:
    with pytest.raises(ConfigError, match=complaint):
        parse_params([pair])
