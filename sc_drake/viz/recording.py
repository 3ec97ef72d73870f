"""Meshcat recordings saved as standalone HTML files."""

from __future__ import annotations

from pathlib import Path

from pydrake.geometry import Meshcat


def save_static_html(meshcat: Meshcat, path: Path) -> Path:
    """Write ``meshcat.StaticHtml()`` (scene + published recording) to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml())
    return path
