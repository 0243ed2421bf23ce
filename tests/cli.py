"""What the tests share to drive the command line and read what a run wrote."""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET


def sphdyna(*args, cwd=None, **kw):
    """`python -m sphdyna ARGS` as a user runs it (no debug tracebacks), captured."""
    env = dict(os.environ)
    env.pop("SPHDYNA_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "sphdyna", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=900, **kw)


from sphdyna.runner import log_lines  # noqa: F401  (the stamp taken off each line)


def read_pvd(path):
    """(time, state file) of every DataSet a PVD lists, read with the standard library."""
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), os.path.join(os.path.dirname(path), d.get("file")))
            for d in root.iter("DataSet")]
