"""Perception parameters for offline re-perception, set from ``--param section.field=value`` pairs.

The defaults are the parameters the recorder perceives with, so re-perceiving with no ``--param``
reproduces the recorded results. Each section is one perception config (``screen``, ``widgets``,
``ocr``, ``compare``), validated by the config's own constructor.
"""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Union, get_args, get_origin, get_type_hints

from robotest.errors import ConfigError, PerceptionError
from robotest.perception.compare import CompareConfig
from robotest.perception.ocr import OcrConfig
from robotest.perception.screen import ScreenConfig
from robotest.perception.widgets import WidgetConfig


@dataclass(frozen=True)
class PerceptionParams:
    """Every tunable of perception and the comparator; the defaults are the recorder's."""

    screen: ScreenConfig = field(default_factory=ScreenConfig)
    widgets: WidgetConfig = field(default_factory=WidgetConfig)
    ocr: OcrConfig = field(default_factory=OcrConfig)
    compare: CompareConfig = field(default_factory=CompareConfig)

    def changed_fields(self) -> dict[str, object]:
        """``section.field`` -> value for every parameter that differs from the recorder's default."""
        default = PerceptionParams()
        out: dict[str, object] = {}
        for section in _SECTIONS:
            ours, theirs = getattr(self, section), getattr(default, section)
            for item in dataclasses.fields(ours):
                if getattr(ours, item.name) != getattr(theirs, item.name):
                    out[f"{section}.{item.name}"] = getattr(ours, item.name)
        return out

    @property
    def is_default(self) -> bool:
        return not self.changed_fields()


_SECTIONS = ("screen", "widgets", "ocr", "compare")


def known_keys() -> list[str]:
    """Every ``section.field`` a ``--param`` may set."""
    defaults = PerceptionParams()
    return [f"{s}.{f.name}" for s in _SECTIONS for f in dataclasses.fields(getattr(defaults, s))]


def parse_params(pairs: Iterable[str]) -> PerceptionParams:
    """``["compare.cell_threshold=10", "ocr.min_confidence=0.7"]`` -> the parameters they set."""
    changes: dict[str, dict[str, Any]] = {s: {} for s in _SECTIONS}
    params = PerceptionParams()
    for pair in pairs:
        key, sep, text = pair.partition("=")
        section, dot, name = key.strip().partition(".")
        if not sep or not dot:
            raise ConfigError(
                f"--param {pair!r}: expected section.field=value, e.g. compare.cell_threshold=10"
            )
        if section not in changes:
            raise ConfigError(f"--param {pair!r}: unknown section {section!r}; known: {', '.join(_SECTIONS)}")
        config = getattr(params, section)
        hints = get_type_hints(type(config))
        if name not in hints:
            raise ConfigError(
                f"--param {pair!r}: {section} has no field {name!r}; known: {', '.join(known_keys())}"
            )
        changes[section][name] = _convert(text.strip(), hints[name], pair)
    built: dict[str, Any] = {}
    for section, values in changes.items():
        try:
            built[section] = dataclasses.replace(getattr(params, section), **values)
        except PerceptionError as err:
            raise ConfigError(f"--param for {section}: {err}") from err
    return PerceptionParams(**built)


def _convert(text: str, hint: Any, pair: str) -> Any:
    origin = get_origin(hint)
    if origin in (Union, types.UnionType):
        options = [a for a in get_args(hint) if a is not type(None)]
        if text.lower() in ("none", "null", ""):
            return None
        return _convert(text, options[0], pair)
    if origin is tuple:
        parts = [p for p in text.replace("x", ",").split(",") if p.strip()]
        kinds = get_args(hint)
        if len(kinds) == 2 and kinds[1] is Ellipsis:
            kinds = (kinds[0],) * len(parts)
        if len(parts) != len(kinds):
            raise ConfigError(f"--param {pair!r}: expected {len(kinds)} comma-separated values")
        return tuple(_convert(p.strip(), k, pair) for p, k in zip(parts, kinds, strict=True))
    try:
        if hint is bool:
            if text.lower() not in ("true", "false", "1", "0", "yes", "no"):
                raise ValueError(text)
            return text.lower() in ("true", "1", "yes")
        if hint in (int, float, str):
            return hint(text)
    except ValueError:
        raise ConfigError(f"--param {pair!r}: {text!r} is not a {hint.__name__}") from None
    raise ConfigError(f"--param {pair!r}: fields of type {hint} cannot be set from the command line")
