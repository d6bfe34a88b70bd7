"""Bond-graph elements: sources, storage, fields, resistors, two-ports, junctions."""

from .base import Element, Port
from .fields import CField, ICField, IField
from .friction import StickSlip
from .junctions import One, Zero
from .resistors import R, RField
from .signals import (PID, Block, Constant, Derivative, EffortSensor, ExpressionBlock,
                      FirstOrder, FlowSensor, Gain, Integrator, Lookup, Saturation,
                      SecondOrder, Signal, Sum, TransferFunction)
from .sources import MSe, MSf, Se, Sf
from .storage import C, I
from .twoports import GY, MGY, MTF, TF, MultiportTF

__all__ = ["Signal", "Block", "Gain", "Sum", "Integrator", "TransferFunction", "FirstOrder",
           "SecondOrder", "Derivative", "Saturation", "Lookup", "PID", "ExpressionBlock",
           "Constant", "EffortSensor", "FlowSensor", "Element", "Port", "Se", "Sf", "MSe", "MSf", "R", "RField", "StickSlip", "C", "I", "CField", "IField",
           "ICField", "TF", "GY", "MTF", "MGY", "MultiportTF", "Zero", "One"]
