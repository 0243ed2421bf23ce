"""sphdyna: SPH solver for LS-DYNA-style keyword decks."""

__version__ = "0.1.0"
