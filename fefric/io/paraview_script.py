"""A ParaView Python script that opens a run already styled (``fefric paraview DIR``).

The script shows, at the last written step: the contact face (``contact_face/``),
warped by the displacement and coloured by the wear depth (a wear scene) or the contact
pressure, with the face's own colour range; the block around it, warped, grey and half
transparent; the counterface's wear track (``counterface/``) where it is kept, in a
colour map of its own; the camera looking along the plane normal into the block, as
``fefric plot`` does. It runs in ParaView (``paraview --script=SCRIPT``) or in
``pvpython`` (``pvpython SCRIPT --screenshot PIC.png`` draws a picture, off screen with
``xvfb-run -a``), and uses only ParaView's own Python (``paraview.simple``), not fefric.
"""

from pathlib import Path

from fefric.io.folder import CONTACT_FACE_FOLDER, COUNTERFACE_FOLDER, SERIES_FILE

__all__ = ["paraview_script", "SCRIPT_NAME"]

#: the script's default name in the run folder
SCRIPT_NAME = "open_in_paraview.py"

_TEMPLATE = '''"""Open the fefric run in {folder!r} in ParaView, styled: written by fefric paraview.

paraview --script={script}
pvpython {script} --screenshot PICTURE.png   (xvfb-run -a pvpython ... without a display)
"""

import sys

from paraview.simple import (
    ColorBy,
    GetActiveViewOrCreate,
    GetAnimationScene,
    GetColorTransferFunction,
    GetScalarBar,
    PVDReader,
    Render,
    SaveScreenshot,
    Show,
    Transform,
    WarpByVector,
)

FOLDER = {folder!r}
FIELD = {field!r}  # the contact field that colours the face
LOOK = {look!r}  # the direction of view: the plane's normal into the block (2D: -z)
T1 = {t1!r}  # the plane's first tangent: to the right in the picture
UP = {up!r}  # the picture's up (3D: -t2, so that t1 points right, as fefric plot)

view = GetActiveViewOrCreate("RenderView")
block = PVDReader(FileName=FOLDER + "/{series}")
face = PVDReader(FileName=FOLDER + "/{face}/{series}")
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = face.TimestepValues[-1] if face.TimestepValues else 0.0

# 3D: the block as its edges (a surface would cover, or coincide with, the face seen
# from the plane); 2D: the block grey, the contact line over its edge
warped_block = WarpByVector(Input=block, Vectors=["POINTS", "displacement"])
block_display = Show(warped_block, view)
block_display.SetRepresentationType({block_representation!r})
block_display.ColorArrayName = ["POINTS", ""]  # a solid colour
block_display.AmbientColor = block_display.DiffuseColor = {block_colour!r}

warped_face = WarpByVector(Input=face, Vectors=["POINTS", "displacement"])
face_display = Show(warped_face, view)
face_display.SetRepresentationType("Surface With Edges")
face_display.LineWidth, face_display.RenderLinesAsTubes = 8.0, 1  # the 2D contact line
ColorBy(face_display, ("POINTS", FIELD))
face_colours = GetColorTransferFunction(FIELD)
face_display.RescaleTransferFunctionToDataRange(False, True)  # the face's own range
face_display.SetScalarBarVisibility(view, True)
face_bar = GetScalarBar(face_colours, view)
face_bar.Title, face_bar.WindowLocation = FIELD + " (contact face)", "Lower Right Corner"


def style(bar):
    """A small horizontal bar below the picture."""
    bar.Orientation, bar.HorizontalTitle, bar.ScalarBarLength = "Horizontal", 1, 0.33
    bar.TitleFontSize, bar.LabelFontSize = 8, 7


style(face_bar)

{counterface}
view.CameraFocalPoint = [0.0, 0.0, 0.0]
view.CameraPosition = [-n for n in LOOK]
view.CameraViewUp = UP
view.CameraParallelProjection = 1
view.ResetCamera()
view.CameraParallelScale *= 1.3  # room for the colour bars below
Render(view)

if "--screenshot" in sys.argv:
    picture = sys.argv[sys.argv.index("--screenshot") + 1]
    SaveScreenshot(picture, view, ImageResolution=[1200, 900])
    low, high = face_colours.RGBPoints[0], face_colours.RGBPoints[-4]
    print(f"{{FIELD}} colour range {{low!r}} {{high!r}} at t = {{scene.AnimationTime!r}}")
'''

_COUNTERFACE = """# the counterface's track lies in the plane, between the camera and the face:
# beside the block, moved along t1 by 1.2 times the track's extent along t1
track = PVDReader(FileName=FOLDER + "/{folder}/{series}")
track.UpdatePipeline(scene.AnimationTime)
bounds = track.GetDataInformation().GetBounds()
ends = [(bounds[0], bounds[1]), (bounds[2], bounds[3]), (bounds[4], bounds[5])]
along = [sum(max(e[0] * t, e[1] * t) for e, t in zip(ends, T1)), 0.0]
along[1] = sum(min(e[0] * t, e[1] * t) for e, t in zip(ends, T1))
shift = 1.2 * (max(along) - min(along))
beside = Transform(Input=track)
beside.Transform.Translate = [shift * t for t in T1]
track_display = Show(beside, view)
ColorBy(track_display, ("POINTS", "counterface_wear_depth"))
track_display.RescaleTransferFunctionToDataRange(False, True)
track_colours = GetColorTransferFunction("counterface_wear_depth")
track_colours.ApplyPreset("Inferno (matplotlib)", True)
track_display.SetScalarBarVisibility(view, True)
track_bar = GetScalarBar(track_colours, view)
track_bar.Title = "counterface_wear_depth (the track, right)"
track_bar.WindowLocation = "Upper Left Corner"
style(track_bar)
"""


def paraview_script(out_dir, script, dim, normal, t1, wear):
    """The text of the script for the run in ``out_dir`` (of dimension ``dim``; a wear
    scene: ``wear``), saved as ``script``; ``normal`` and ``t1`` the plane's (3
    components each)."""
    import numpy as np

    out_dir = Path(out_dir).resolve()
    if dim == 3:
        look, up = normal, -np.cross(normal, t1)
        representation, colour = "Feature Edges", [0.2, 0.2, 0.2]
    else:
        look, up = np.array([0.0, 0.0, -1.0]), np.array([0.0, 1.0, 0.0])
        representation, colour = "Surface With Edges", [0.8, 0.8, 0.8]
    track = out_dir / COUNTERFACE_FOLDER / SERIES_FILE
    counterface = (
        _COUNTERFACE.format(folder=COUNTERFACE_FOLDER, series=SERIES_FILE) if track.exists() else ""
    )
    return _TEMPLATE.format(
        folder=str(out_dir),
        script=str(script),
        field="wear_depth" if wear else "contact_pressure",
        look=[float(x) for x in look],
        t1=[float(x) for x in t1],
        up=[float(x) for x in up],
        block_representation=representation,
        block_colour=colour,
        series=SERIES_FILE,
        face=CONTACT_FACE_FOLDER,
        counterface=counterface,
    )
