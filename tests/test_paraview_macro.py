"""sphdyna/paraview/spheres.py run headless by real pvpython (on Xvfb): the picture of a run
with a rigid container is not empty, the spheres of the raw h cover far more of it than
those of 0.3 h, and the container's surfaces series is drawn with them; the README's
picture of the demo has particles of 4 pixels at least and a camera fitted to them."""
import os
import shutil
import subprocess

import numpy as np
import pytest

from cli import sphdyna
from sphdyna.validation.cases import DECKS, ROOT

MACRO = os.path.join(ROOT, "sphdyna", "paraview", "spheres.py")
HAVE = shutil.which("pvpython") is not None and shutil.which("xvfb-run") is not None

pytestmark = pytest.mark.skipif(not HAVE and not os.environ.get("CI"),
                                reason="pvpython or xvfb-run not installed (make test "
                                       "installs them)")


_LAST = [""]   # the macro's output of the last picture


def _picture(args, png):
    for _ in range(3):   # xvfb-run -a can lose the race for a display number: try again
        r = subprocess.run(["xvfb-run", "-a", "pvpython", MACRO, *map(str, args), "--png",
                            str(png)], capture_output=True, text=True, timeout=300)
        if r.returncode == 0:
            break
    assert r.returncode == 0, r.stdout + r.stderr
    _LAST[:] = [r.stdout]
    from PIL import Image
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    background = img[2, 2]
    return img, np.any(np.abs(img - background) > 12, axis=2)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("pv")
    r = sphdyna("run", os.path.join(DECKS, "tank_rigid_container_2d.k"), "--out", out,
                "--end-time", "0.05", "-q")
    assert r.returncode == 0, r.stderr
    return out / "tank_rigid_container_2d.pvd"


@pytest.mark.slow
def test_spheres_of_h_and_of_0_3_h(run, tmp_path):
    _, small = _picture([run], tmp_path / "small.png")
    img, big = _picture([run, "--raw-h", "--field", "velocity"], tmp_path / "big.png")
    # the surfaces and the scalar bar alone already colour part of the picture; the
    # spheres of diameter h (touching, 1.2 spacings) cover the water's whole rectangle
    assert small.mean() > 0.005
    assert big.mean() > small.mean() + 0.1
    # the container's series is drawn beside the particles (and not for a run without it)
    assert "drew tank_rigid_container_2d_surfaces.pvd" in _LAST[0]
    bare = tmp_path / "bare"
    shutil.copytree(run.parent, bare, ignore=shutil.ignore_patterns("*_surfaces*"))
    _picture([bare / run.name], tmp_path / "alone.png")
    assert "_surfaces.pvd" not in _LAST[0]


@pytest.fixture(scope="module")
def dam(tmp_path_factory):
    out = tmp_path_factory.mktemp("dam")
    r = sphdyna("run", os.path.join(DECKS, "dam_break_2d.k"), "--out", out, "--end-time",
                "0.05", "-q")
    assert r.returncode == 0, r.stderr
    return out / "dam_break_2d.pvd"


@pytest.mark.slow
def test_readme_picture_has_visible_particles_and_a_fitted_camera(dam, tmp_path):
    """The README's command on the demo run: spheres of 0.3 h are about a pixel wide there,
    so each particle is also a dot of 4 pixels (--min-px 0: spheres only), and the camera
    fits the water to the picture left of the colour bar."""
    img, dots = _picture([dam, "--field", "pressure"], tmp_path / "view.png")
    _, bare = _picture([dam, "--field", "pressure", "--min-px", "0"], tmp_path / "bare.png")
    width = img.shape[1]
    left = slice(0, int(0.8 * width))      # the colour bar is right of it
    # every one of the 3,200 particles covers a disc of 4 pixels at least (8 px apart, the
    # dots hardly overlap); the spheres alone cover less
    disc = 0.8 * np.pi * 2.0 ** 2
    assert dots[:, left].sum() / 3200 > disc > bare[:, left].sum() / 3200
    cols = np.flatnonzero(dots[:, left].any(axis=0))
    rows = np.flatnonzero(dots[:, left].any(axis=1))
    # the water fills the height or the width left of the bar, with a margin all round (the
    # camera of before left a wide border: the particles spanned 0.35 of the height)
    height = img.shape[0]
    assert cols.min() > 5 and cols.max() < 0.8 * width and rows.min() > 5 and \
        rows.max() < height - 5
    assert max((rows.max() - rows.min()) / height,
               (cols.max() - cols.min()) / (0.8 * width)) > 0.85


def test_missing_run_is_one_line(tmp_path):
    r = subprocess.run(["xvfb-run", "-a", "pvpython", MACRO, str(tmp_path / "none.pvd")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2
    assert "does not exist" in r.stderr
