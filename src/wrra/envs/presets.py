"""Named house layouts shipped as JSON in ``data/layouts/<name>.json``.

>>> PRESETS
('apartment', 'corridor', 'loop', 'paper')

``paper`` is the paper's house (section 3): a hallway with potted plants, a kitchen,
a living room, a bathroom, three bedrooms and a dining room; the robot starts in the
living room and looks for the kitchen. ``apartment`` is a five-room flat without a
hallway, ``corridor`` a long hallway with rooms on both sides, ``loop`` six rooms in
a ring.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from wrra._data import data_dir
from wrra.envs.layout import ConceptSource, HouseLayout
from wrra.errors import LayoutError

__all__ = ["PRESETS", "load_layout", "load_preset", "preset_path"]

#: The names of the shipped layouts, sorted.
PRESETS: tuple[str, ...] = ("apartment", "corridor", "loop", "paper")


def preset_path(name: str) -> Path:
    """The JSON file of a preset."""
    if name not in PRESETS:
        raise LayoutError(f"unknown preset {name!r} (presets: {', '.join(PRESETS)})")
    return data_dir() / "layouts" / f"{name}.json"


@functools.cache
def _load_cached(name: str) -> HouseLayout:
    return HouseLayout.from_json(preset_path(name))


@functools.lru_cache(maxsize=256)
def _validated(layout: HouseLayout) -> None:
    layout.validate()


def load_preset(name: str, kb: ConceptSource | None = None) -> HouseLayout:
    """Load and validate a preset by name (cached when ``kb`` is the default KB).

    Raises:
        LayoutError: the name is not one of :data:`PRESETS`, or its file is invalid.
    """
    if kb is None:
        return _load_cached(name)
    return HouseLayout.from_json(preset_path(name), kb=kb)


def load_layout(
    spec: str | os.PathLike[str] | HouseLayout, kb: ConceptSource | None = None
) -> HouseLayout:
    """A layout from a preset name, a JSON file path or a :class:`HouseLayout`.

    A ``HouseLayout`` is validated (once per distinct value with the default KB) and
    returned; a name in :data:`PRESETS` loads that preset; anything else is read as a
    JSON file.

    Raises:
        LayoutError: ``spec`` is neither a preset name nor a readable layout file,
            or the layout is invalid.
    """
    if isinstance(spec, HouseLayout):
        if kb is not None:
            return spec.validate(kb)
        try:
            _validated(spec)
        except TypeError:  # a layout built with lists inside cannot be a cache key
            spec.validate()
        return spec  # the caller's own value, not an equal one from the cache
    if isinstance(spec, str) and spec in PRESETS:
        return load_preset(spec, kb=kb)
    if isinstance(spec, str | os.PathLike):
        path = Path(spec)
        if path.is_file():
            return HouseLayout.from_json(path, kb=kb)
        raise LayoutError(
            f"layout {str(spec)!r}: neither a preset ({', '.join(PRESETS)}) nor an existing "
            "JSON file"
        )
    raise LayoutError(
        f"layout {spec!r}: expected a preset name, a JSON file path or a HouseLayout, "
        f"got {type(spec).__name__}"
    )
