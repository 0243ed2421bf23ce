"""Reference studies that ship as decks and are reported in docs/ (`make studies`).

- `sphdyna.studies.container`: measurements on a container run (fluid height, expected
  hydrostatic height, neighbour counts per part, pressure against depth).
- `sphdyna.studies.run`: runs the two container studies of the smoothing-length
  specification (small constant h against varying h, 3D and the 2D twins) and writes
  docs/studies.md with its figures in docs/img/.
"""
