"""Input and output: the scene file, the results on disk, progress, pictures."""

from fefric.io.output import (
    HistoryWriter,
    SeriesWriter,
    read_checkpoint,
    read_series,
    write_checkpoint,
)
from fefric.io.progress import Progress
from fefric.io.scene import (
    DEFAULT_SCENE,
    ContactSettings,
    Cycles,
    LoadSegment,
    Material,
    MeshSpec,
    OutputSettings,
    Plane,
    Scene,
    SolverSettings,
    default_scene,
    load_scene,
    scene_from_dict,
    scene_to_dict,
)

__all__ = [
    "Scene",
    "MeshSpec",
    "Material",
    "Plane",
    "ContactSettings",
    "LoadSegment",
    "Cycles",
    "SolverSettings",
    "OutputSettings",
    "DEFAULT_SCENE",
    "load_scene",
    "scene_from_dict",
    "scene_to_dict",
    "default_scene",
    "SeriesWriter",
    "HistoryWriter",
    "write_checkpoint",
    "read_checkpoint",
    "read_series",
    "Progress",
]
