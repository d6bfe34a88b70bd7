"""The flexible drill string: mode shapes, section, kinematics/energy, component."""

from .component import DrillString, DrillStringField
from .kinematics import string_energy
from .layout import Mud, StringLayout
from .section import PipeSection

__all__ = ["DrillString", "DrillStringField", "PipeSection", "StringLayout", "Mud",
           "string_energy"]
