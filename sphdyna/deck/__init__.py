"""Keyword deck reader: text and cards in, a validated sphdyna.model.Scene out."""

from __future__ import annotations

from sphdyna.model import Scene, validate

from .reader import DeckReader


def read_deck(path, overrides: dict[str, str] | None = None, for_run: bool = False,
              collect: bool = False) -> Scene:
    """Read a deck (with its includes), build the Scene and validate it.

    overrides: parameter name -> value text (CLI ``-p NAME=VALUE``); each replaces the
    value of the deck's *PARAMETER of that name (names are case-insensitive).
    Raises sphdyna.model.InputError; every keyword and field the engine does not model is
    raised at once as InputErrors (or, with ``collect``, kept in ``scene.problems``).
    """
    scene = DeckReader(path, overrides).read()
    validate(scene, for_run=for_run, collect=collect)
    return scene


__all__ = ["read_deck"]
