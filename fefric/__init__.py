"""fefric: FE frictional contact with anisotropic friction and wear (Mróz & Stupkiewicz 1994)."""

__version__ = "0.1.0"
