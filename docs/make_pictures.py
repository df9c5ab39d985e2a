"""The README's pictures: ``fefric plot`` of a 3D and two 2D runs, and ``fefric diagrams``.

Runs three small shipped scenes (examples/scenes/wear_punch_3d.toml,
block_sliding_2d.toml and cattaneo_mindlin_2d.toml, into results/docs/), draws them with
``fefric plot`` and the elliptic law of examples/laws/ with ``fefric diagrams``, and
writes the pictures into docs/img/ (the matplotlib ones reduced to a 256-colour palette,
to keep them small):

- ``plot_3d.png``: wear_depth of the punch on its contact face (the face's colour range),
  the contact face and an oblique view;
- ``plot_2d.png`` and ``plot_2d_contact.png``: contact_pressure of the 2D block along its
  contact line, and the curves p, q and the contact status along its contact face;
- ``plot_stick_slip.png``: the curves of the Cattaneo–Mindlin cylinder, pressed and
  sheared: a stick zone in the middle of the contact, slip at its edges;
- ``diagrams.png``: the fundamental diagrams (a)–(f).

Run from the repository root: ``.venv/bin/python docs/make_pictures.py [--out DIR]``.
"""

import argparse
import shutil
from pathlib import Path

from fefric.cli import main as fefric
from fefric.io.plot import plot_field

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "examples" / "scenes"
#: (scene, field, the names of the pictures kept: the block's, the curves' (2D) or None)
PLOTS = (
    ("wear_punch_3d.toml", "wear_depth", ("plot_3d.png", None)),
    ("block_sliding_2d.toml", "contact_pressure", ("plot_2d.png", "plot_2d_contact.png")),
    ("cattaneo_mindlin_2d.toml", "contact_status", (None, "plot_stick_slip.png")),
)
WINDOW = (1200, 480)  # pixels of the 3D picture (``fefric plot`` draws 1500 x 600)


def _small_png(path):
    """Rewrite a matplotlib PNG with a 256-colour palette (a third of the size, the same
    look: its few flat colours fit; the shaded renders would show bands, so they stay)."""
    from PIL import Image

    with Image.open(path) as image:
        reduced = image.convert("RGB").quantize(256)
    reduced.save(path, optimize=True)


def make_pictures(out=ROOT / "docs" / "img", work=ROOT / "results" / "docs"):
    """Write the pictures into ``out`` (runs in ``work``); return their paths."""
    out, work = Path(out), Path(work)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for scene, field, names in PLOTS:
        run_dir = work / Path(scene).stem
        status = fefric(["run", str(SCENES / scene), "--out", str(run_dir), "--quiet"])
        if status != 0:
            raise RuntimeError(f"fefric run {scene} ended with status {status}")
        files = plot_field(run_dir, field, run_dir / "pictures", window_size=WINDOW).files
        for path, name in zip(files, names, strict=False):
            if name is not None:
                written.append(Path(shutil.copyfile(path, out / name)))
    law = ROOT / "examples" / "laws" / "elliptic.toml"
    if fefric(["diagrams", str(law), "--out", str(work / "diagrams")]) != 0:
        raise RuntimeError("fefric diagrams failed")
    shutil.copyfile(work / "diagrams" / "diagrams.png", out / "diagrams.png")
    written.append(out / "diagrams.png")
    for path in written:
        if path.name in ("plot_2d_contact.png", "plot_stick_slip.png", "diagrams.png"):
            _small_png(path)
    return written


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "img"), help="picture folder")
    args = parser.parse_args()
    for path in make_pictures(Path(args.out)):
        print(f"{path}: {path.stat().st_size // 1024} KB")
