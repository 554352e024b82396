"""EMG channel labels -> side and model muscle, by the shipped table ``emg/label_muscles.json``.

A label is split into a side (``R_``/``L_``, ``R ``/``L ``, ``Right``/``Left``, ``RT``/``LT`` before, or
``_R``/``_L``/``RT``/``LT`` after the name) and a muscle name; punctuation becomes spaces; the table's
patterns (first match wins) give the paper abbreviation (``RF``, ``HAM``, …) or None for a muscle the
2-D model lacks (peroneus, gluteus medius, …). A user table of the same shape replaces the shipped one.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from gaitsim.errors import InputFileError
from gaitsim.paths import reference_file

SIDE_WORDS = ("right", "left", "rt", "lt", "r", "l")


@dataclass(frozen=True)
class EmgMap:
    """Ordered (compiled pattern, muscle abbreviation or None) rules, and where they came from."""

    rules: tuple[tuple[re.Pattern, str | None], ...]
    source: str


@dataclass(frozen=True)
class EmgLabel:
    """What a channel label says: ``side`` "r"/"l" (None if unstated), ``name`` (cleaned), ``muscle``
    (paper abbreviation; None when the model has no such muscle or the name is unknown), ``known``
    (the table matched the name)."""

    label: str
    side: str | None
    name: str
    muscle: str | None
    known: bool


def _compile(data: dict, source: str) -> EmgMap:
    try:
        rules = tuple((re.compile(p, re.IGNORECASE), m) for p, m in data["patterns"])
    except (KeyError, TypeError, ValueError, re.error) as exc:
        raise InputFileError(
            f"EMG map: expected {{'patterns': [[regex, muscle|null], …]}} ({exc})", source
        ) from None
    return EmgMap(rules, source)


@lru_cache(maxsize=4)
def load_emg_map(path: str | None = None) -> EmgMap:
    """The shipped label table, or the user's JSON file at ``path`` (same shape)."""
    file = Path(path) if path else reference_file("emg", "label_muscles.json")
    try:
        data = json.loads(file.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputFileError(f"cannot read the EMG map: {exc.strerror}", file) from None
    except json.JSONDecodeError as exc:
        raise InputFileError(f"EMG map is not JSON: {exc.msg} (line {exc.lineno})", file) from None
    return _compile(data, str(file))


def _clean(name: str) -> str:
    return re.sub(r"[\s_.:/-]+", " ", name).strip().lower()


def parse_emg_label(label: str, table: EmgMap | None = None) -> EmgLabel:
    """Side and model muscle of one EMG channel label (see the module docstring)."""
    table = table or load_emg_map()
    text = label.rsplit(":", 1)[-1].strip()
    text = re.sub(r"^(emg|voltage|analog)[\s_.:-]+|[\s_.:-]*emg$", "", text, flags=re.IGNORECASE) or text
    side, name = None, text
    for word, rest in _side_splits(text):
        if _match(table, _clean(rest)) is not None:
            side, name = word[0].lower(), rest
            break
    cleaned = _clean(name)
    rule = _match(table, cleaned)
    return EmgLabel(label, side, cleaned, None if rule is None else rule[1], rule is not None)


def _side_splits(text: str) -> list[tuple[str, str]]:
    """Every (side word, rest) reading of a label: ``R_TA``, ``RTA``, ``Right TA``, ``TA_R``, ``SOL RT``."""
    splits = []
    lower = text.lower()
    for word in SIDE_WORDS:
        if lower.startswith(word) and len(text) > len(word):
            splits.append((word, text[len(word) :].lstrip(" _.:-")))
        if lower.endswith(word) and len(text) > len(word) and text[-len(word) - 1] in " _.:-":
            splits.append((word, text[: -len(word)].rstrip(" _.:-")))
    return [(w, r) for w, r in splits if r]


def _match(table: EmgMap, name: str) -> tuple[re.Pattern, str | None] | None:
    return next((rule for rule in table.rules if rule[0].fullmatch(name)), None)


def is_emg_channel(label: str, description: str = "", table: EmgMap | None = None) -> bool:
    """True when the label names a muscle of the table or the label/description says EMG."""
    if "emg" in f"{label} {description}".lower():
        return True
    return parse_emg_label(label, table).known
