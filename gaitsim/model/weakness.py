"""Muscle weakness as build-time scale factors on maximum isometric force."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from gaitsim.errors import ConfigError
from gaitsim.model.names import MUSCLE_NAMES, PAPER_ABBREVIATIONS


def _valid_names() -> str:
    return ", ".join(list(MUSCLE_NAMES) + sorted(PAPER_ABBREVIATIONS))


def _muscles_named(name: str) -> list[str]:
    """Muscles a weakness key refers to: one muscle, or both legs' for an abbreviation."""
    if name in MUSCLE_NAMES:
        return [name]
    base = PAPER_ABBREVIATIONS.get(name.upper())
    if base is None:
        raise ConfigError(f"unknown muscle {name!r} in weakness; valid names: {_valid_names()}")
    return [f"{base}_r", f"{base}_l"]


def _checked_factor(name: str, factor: float) -> float:
    try:
        value = float(factor)
    except (TypeError, ValueError):
        raise ConfigError(f"weakness factor for {name!r} is not a number: {factor!r}") from None
    if not 0.0 < value <= 1.0:
        raise ConfigError(f"weakness factor for {name!r} must be in (0, 1], got {factor!r}")
    return value


def resolve_weakness(weakness: Mapping[str, float] | None) -> dict[str, float]:
    """Map any accepted keys (muscle names or paper abbreviations) to one factor per muscle name.

    Every muscle appears in the result (1.0 where not weakened); a muscle named twice keeps the last factor.
    """
    factors = dict.fromkeys(MUSCLE_NAMES, 1.0)
    for name, factor in (weakness or {}).items():
        value = _checked_factor(name, factor)
        for muscle in _muscles_named(name):
            factors[muscle] = value
    return factors


def parse_weakness(items: Iterable[str]) -> dict[str, float]:
    """Parse ``["SOL=0.6", "gastroc_l=0.8"]`` into ``{"soleus_r": 0.6, "soleus_l": 0.6, "gastroc_l": 0.8}``.

    Abbreviations (SOL, GAS, ...) mean both legs. Raises :class:`ConfigError` for a malformed item, an
    unknown name or a factor outside (0, 1]; the message lists the valid names.
    """
    parsed: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ConfigError(f"weakness {item!r} is not NAME=FACTOR; valid names: {_valid_names()}")
        factor = _checked_factor(name.strip(), value.strip())
        for muscle in _muscles_named(name.strip()):
            parsed[muscle] = factor
    return parsed


def weakness_label(weakness: Mapping[str, float], sep: str = "_") -> str:
    """Short words for a weakness, both legs folded into the paper's abbreviation: ``{"soleus_r": 0.6,
    "soleus_l": 0.6, "gastroc_l": 0.8}`` -> ``"SOL0.6_gastroc_l0.8"``; ``""`` for none."""
    factors = {m: f for m, f in resolve_weakness(weakness).items() if f != 1.0}
    words = []
    for abbr, base in sorted(PAPER_ABBREVIATIONS.items(), key=lambda kv: MUSCLE_NAMES.index(kv[1] + "_r")):
        r, left = factors.get(f"{base}_r"), factors.get(f"{base}_l")
        if r is not None and r == left:
            words.append(f"{abbr}{r:g}")
            del factors[f"{base}_r"], factors[f"{base}_l"]
    words += [f"{m}{f:g}" for m, f in sorted(factors.items(), key=lambda kv: MUSCLE_NAMES.index(kv[0]))]
    return sep.join(words)
