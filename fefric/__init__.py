"""fefric: FE frictional contact with anisotropic friction and wear (Mróz & Stupkiewicz 1994)."""

__version__ = "0.1.0"
__all__ = ["sweep"]


def __getattr__(name):
    # ``fefric.sweep`` without importing numpy at ``import fefric`` (the command line
    # sets the BLAS threads before numpy is first imported)
    if name == "sweep":
        from fefric.sweeps import sweep

        return sweep
    raise AttributeError(f"module 'fefric' has no attribute {name!r}")
