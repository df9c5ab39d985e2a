"""Friction and wear laws of Mróz & Stupkiewicz (1994) as pure, vectorised functions."""

from . import asperity, closed_forms
from .law import AsperityLaw, CurvePoint, PotentialLaw, convexity_margin
from .limits import AsperityLimit, Coulomb, Elliptic, Fourier, Superelliptic
from .potentials import Associated, EllipticPotential, PowerPotential
from .rule import PointRule, inverse_rule, point_rule
from .table import LawFile, admissible_p, law_from_table, load_law
from .wear import WearLaw, jacobs_model, wear_from_table

__all__ = [
    "asperity",
    "closed_forms",
    "AsperityLaw",
    "CurvePoint",
    "PotentialLaw",
    "convexity_margin",
    "AsperityLimit",
    "Coulomb",
    "Elliptic",
    "Fourier",
    "Superelliptic",
    "Associated",
    "EllipticPotential",
    "PowerPotential",
    "PointRule",
    "inverse_rule",
    "point_rule",
    "admissible_p",
    "law_from_table",
    "load_law",
    "LawFile",
    "WearLaw",
    "jacobs_model",
    "wear_from_table",
]
