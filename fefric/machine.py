"""What this machine has, probed in one place: the memory a process can use, and the
optional packages some settings need. The scene schema asks none of it (a scene
validates the same everywhere); :mod:`fefric.preflight` and the solver's choices do."""

import importlib.util
import os

__all__ = ["available_memory", "processors", "pyamg_installed"]


def processors():
    """The processors this process may run on (its CPU affinity where the OS tells it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def available_memory():
    """Bytes of memory this process can still use: Linux's MemAvailable (else the physical
    memory), capped by the address-space limit (``RLIMIT_AS``); None where neither is
    known."""
    available = None
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    available = int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    if available is None:
        try:
            available = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        except (AttributeError, ValueError, OSError):
            pass
    try:
        import resource

        limit = resource.getrlimit(resource.RLIMIT_AS)[0]
        if limit != resource.RLIM_INFINITY:
            available = limit if available is None else min(available, limit)
    except (ImportError, ValueError, OSError):
        pass
    return available


def pyamg_installed():
    """Whether pyamg (the iterative path's multigrid) can be imported."""
    try:
        return importlib.util.find_spec("pyamg") is not None
    except (ImportError, ValueError):  # a module entry of None: hidden
        return False
