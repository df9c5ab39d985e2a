"""The README's pictures (docs/make_pictures.py) and the docs stand alone."""

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PICTURES = (
    "plot_3d.png",
    "plot_2d.png",
    "plot_2d_contact.png",
    "plot_stick_slip.png",
    "diagrams.png",
)


def _make_pictures_module():
    spec = importlib.util.spec_from_file_location(
        "make_pictures", ROOT / "docs" / "make_pictures.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_make_pictures_writes_every_picture_with_content(out_dir):
    pytest.importorskip("pyvista")
    import matplotlib.image

    written = _make_pictures_module().make_pictures(out_dir / "img", out_dir / "work")
    assert sorted(p.name for p in written) == sorted(PICTURES)
    sizes = {}
    for path in written:
        image = matplotlib.image.imread(path)[..., :3]
        sizes[path.name] = image.shape[:2]
        colours = np.unique((image * 255).astype(np.uint8).reshape(-1, 3), axis=0)
        assert len(colours) > 20, path.name  # not one colour, not blank
        assert path.stat().st_size < 300_000, path.name
    assert sizes["plot_3d.png"] == (480, 1200)  # make_pictures.WINDOW
    assert sizes["diagrams.png"] == (850, 1300)  # 13 x 8.5 in at 100 dpi


def test_readme_shows_the_committed_pictures_and_links_only_inside_the_repository():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for name in PICTURES:
        assert f"docs/img/{name}" in readme, name
        assert (ROOT / "docs" / "img" / name).stat().st_size < 300_000
    for doc in ("README.md", "DESIGN.md", "docs/CONVENTIONS.md", "BENCHMARKS.md", "TRIED.md"):
        text = (ROOT / doc).read_text(encoding="utf-8")
        assert "../shared" not in text and "/work/" not in text, doc
        for target in re.findall(r"\]\(([^)#]+)\)", text):  # relative links resolve
            if not target.startswith("http"):
                assert ((ROOT / doc).parent / target).exists(), (doc, target)


def _readme():
    return (ROOT / "README.md").read_text(encoding="utf-8")


def test_the_readme_names_every_example_scene_and_sweep_file():
    """The Cattaneo–Mindlin example and scene and dead_load_3d.toml were missing."""
    readme = _readme()
    for script in sorted((ROOT / "examples").glob("*.py")):
        if not script.stem.startswith("_"):
            assert f"examples/{script.name}" in readme, script.name
    for folder in ("scenes", "sweeps"):
        for path in sorted((ROOT / "examples" / folder).glob("*.toml")):
            assert path.name in readme, path.name


def test_the_readme_names_every_make_target():
    """make test-superlu, make clean (which deletes results/), make setup and make format
    were missing."""
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    targets = re.search(r"^\.PHONY: (.*)$", makefile, re.M).group(1).split()
    readme = " ".join(_readme().split())
    for target in targets:
        assert f"make {target}" in readme, target
    assert "`make clean` deletes" in readme and "`results/`, the default folder" in readme


def test_run_scene_names_every_solver_path():
    from fefric.run import run_scene
    from fefric.solve.paths import PATHS

    doc = " ".join(run_scene.__doc__.split())
    for path in PATHS:
        assert f'"{path}"' in doc, path
