"""`make bench`: every benchmark, figures printed (and recorded by hand in docs/performance.md)."""
import importlib
import sys

SUITES = ["bench.deck_read", "bench.grid", "bench.step", "bench.vtu"]

if __name__ == "__main__":
    names = sys.argv[1:] or SUITES
    for name in names:
        print(f"== {name}", flush=True)
        importlib.import_module(name).main()
