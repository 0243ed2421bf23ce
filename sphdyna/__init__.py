"""sphdyna: SPH solver for LS-DYNA-style keyword decks."""
import os

# numba's OpenMP workers spin between parallel regions by default; a time step makes many
# short parallel calls, and on a shared machine the spinning made them ~10x slower
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

__version__ = "0.1.0"
