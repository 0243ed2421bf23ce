"""ParaView macro: a run's particles as spheres of diameter 0.3 h (LS-PrePost's SPH view)
or of the raw h, coloured by a field, with the rigid parts' surfaces when the run has any.

With pvpython (headless: ``xvfb-run -a pvpython``)::

    pvpython sphdyna/paraview/spheres.py out/dam_break_2d.pvd [--field pressure]
        [--scale 0.3 | --raw-h] [--time T] [--png picture.png]

In the ParaView GUI: Macros > Import new macro... (this file), open a run's .pvd, select
it, and click the macro: it draws the selected series (its surfaces series too) with the
defaults (0.3 h, coloured by pressure).
"""
import argparse
import os
import sys

from paraview import simple as pv


def draw(pvd=None, field="pressure", scale=0.3, time=None, view=None):
    """Show the run as spheres; returns the view. pvd None: the active source (GUI)."""
    view = view or pv.GetActiveViewOrCreate("RenderView")
    if pvd is not None:
        source = pv.PVDReader(registrationName=os.path.basename(pvd), FileName=pvd)
    else:
        source = pv.GetActiveSource()
        if source is None:
            raise SystemExit("select a run's .pvd in the Pipeline Browser first")
        pvd = getattr(source, "FileName", None)
    disp = pv.Show(source, view)
    # Point Gaussian with 'Scale by array': each point's radius is GaussianRadius x h;
    # a diameter of scale x h is a radius of scale / 2 x h
    disp.SetRepresentationType("Point Gaussian")
    disp.ShaderPreset = "Sphere"
    disp.ScaleByArray = 1
    disp.SetScaleArray = ["POINTS", "h"]
    disp.UseScaleFunction = 0
    disp.GaussianRadius = 0.5 * scale
    if pvd:
        surfaces = pvd[:-len(".pvd")] + "_surfaces.pvd"
        if os.path.exists(surfaces):
            rigid = pv.PVDReader(registrationName=os.path.basename(surfaces),
                                 FileName=surfaces)
            sd = pv.Show(rigid, view)
            sd.SetRepresentationType("Surface With Edges")
            sd.ColorArrayName = ["POINTS", ""]
            sd.DiffuseColor = [0.55, 0.55, 0.6]
            sd.Opacity = 0.35
            print(f"drew {os.path.basename(surfaces)}", flush=True)
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    if time is None:
        scene.AnimationTime = scene.EndTime
    else:
        scene.AnimationTime = float(time)
    # colour once the time is set, so that the range is that of the state shown
    pv.ColorBy(disp, ("POINTS", field))
    disp.RescaleTransferFunctionToDataRange(False, True)
    disp.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(pv.GetColorTransferFunction(field), view)
    bar.WindowLocation = "Upper Right Corner"
    view.ResetCamera()
    pv.Render(view)
    return view


def main(argv):
    ap = argparse.ArgumentParser(prog="spheres.py", description=__doc__.splitlines()[0])
    ap.add_argument("pvd", help="the run's DIR/<stem>.pvd")
    ap.add_argument("--field", default="pressure", help="point field to colour by")
    size = ap.add_mutually_exclusive_group()
    size.add_argument("--scale", type=float, default=0.3,
                      help="sphere diameter in units of h (default 0.3)")
    size.add_argument("--raw-h", action="store_true", help="spheres of diameter h")
    ap.add_argument("--time", type=float, default=None, help="the time shown (default: last)")
    ap.add_argument("--png", default=None, help="save the view to this picture")
    args = ap.parse_args(argv)
    if not os.path.exists(args.pvd):
        print(f"spheres.py: error: {args.pvd} does not exist", file=sys.stderr)
        return 2
    view = draw(os.path.abspath(args.pvd), args.field, 1.0 if args.raw_h else args.scale,
                args.time)
    if args.png:
        pv.SaveScreenshot(args.png, view, ImageResolution=[1000, 700])
        print(f"wrote {args.png}", flush=True)
    return 0


if __name__ == "__main__" and len(sys.argv) > 1:
    rc = main(sys.argv[1:])
    sys.stdout.flush()
    sys.stderr.flush()
    # Debian's ParaView 5.11 can crash tearing down a Point Gaussian view without a
    # display (xvfb): the picture is written by then, so leave without the teardown
    os._exit(rc)
elif __name__ == "__main__":
    draw()   # the GUI's macro button: the selected series
