"""The files a resume finds listed but gone: a VTU of a series (the block's, the contact
face's, the counterface's) deleted, replaced by a folder or cut short after it was
written. Such entries are dropped from the series' ``results.pvd`` (the steps keep
their history rows; their fields cannot be written again without computing the steps
again), and the resume says which.
"""

from pathlib import Path

__all__ = ["is_intact", "drop_lost_steps"]

#: how every VTU of fefric ends (its XML closed after the appended data)
_END = b"</VTKFile>"


def is_intact(path):
    """Whether ``path`` is a file that ends as a VTU file written whole ends (a cheap
    check: reading every VTU of a long run would cost more than the resume)."""
    path = Path(path)
    if not path.is_file():
        return False
    size = path.stat().st_size
    with open(path, "rb") as f:
        f.seek(max(0, size - 64))
        return f.read().rstrip().endswith(_END)


def drop_lost_steps(writer):
    """Drop from ``writer``'s series (a :class:`~fefric.io.output.SeriesWriter`) the
    entries whose VTU file is not intact; returns their paths."""
    lost = [
        writer.out_dir / name for _, name in writer.entries if not is_intact(writer.out_dir / name)
    ]
    if lost:
        writer.drop([path.name for path in lost])
    return lost
