"""The tests build their decks with the project's own deck builders."""
from sphdyna.validation.decks import element_lines, f10, node_lines, tank_deck  # noqa: F401
