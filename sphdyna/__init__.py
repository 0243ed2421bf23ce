"""sphdyna: SPH solver for LS-DYNA-style keyword decks."""
import os

# numba's OpenMP workers spin between parallel regions by default; a time step makes many
# short parallel calls, and on a shared machine the spinning made them ~10x slower
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")



def _kernel_cache():
    """One cache of compiled kernels per install, whatever folder sphdyna runs from: next
    to the package (a checkout's .numba_cache, the one `make` uses), or the user's cache
    folder when that is not writable. NUMBA_CACHE_DIR set by the user wins."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if os.access(here, os.W_OK):
        return os.path.join(here, ".numba_cache")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "sphdyna", "numba")


os.environ.setdefault("NUMBA_CACHE_DIR", _kernel_cache())

__version__ = "0.1.0"
