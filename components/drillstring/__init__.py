"""The flexible drill string: mode shapes, section, kinematics/energy, component."""

from .component import DrillString, DrillStringField
from .kinematics import string_energy
from .section import PipeSection

__all__ = ["DrillString", "DrillStringField", "PipeSection", "string_energy"]
