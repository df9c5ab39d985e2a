"""Node-to-rigid-plane contact: geometry, normal law, anisotropic return map, tangent."""

from .plane import RigidPlane, tangent_basis
from .return_map import OPEN, SLIP, STICK, ContactResponse, contact_response, normal_pressure

__all__ = [
    "RigidPlane",
    "tangent_basis",
    "OPEN",
    "SLIP",
    "STICK",
    "ContactResponse",
    "contact_response",
    "normal_pressure",
]
