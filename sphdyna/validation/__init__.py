"""Validation of sphdyna against independent references (docs/validation.md).

- ``riemann``: exact Riemann solver for the ideal-gas shock tube (Toro 2009).
- ``cases``: the validation decks (Sod shock tube, 2D dam break, still-water tank), how
  they are run and how their error figures are measured.
- ``run``: ``python -m sphdyna.validation.run`` (``make validate``) runs every case and
  writes ``docs/validation.md`` with its plots.
- ``data/``: published reference data, copied with their source lines.
"""
import os

DATA_DIR = os.path.join(os.path.dirname(__file__), "data")
