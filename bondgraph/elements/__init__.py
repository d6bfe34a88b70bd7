"""Bond-graph elements: sources, storage, fields, resistors, two-ports, junctions."""

from .base import Element, Port
from .fields import CField, ICField, IField
from .friction import StickSlip
from .junctions import One, Zero
from .resistors import R, RField
from .sources import MSe, MSf, Se, Sf
from .storage import C, I
from .twoports import GY, MGY, MTF, TF, MultiportTF

__all__ = ["Element", "Port", "Se", "Sf", "MSe", "MSf", "R", "RField", "StickSlip", "C", "I", "CField", "IField",
           "ICField", "TF", "GY", "MTF", "MGY", "MultiportTF", "Zero", "One"]
