"""FMI 2.0 FMU export (Model Exchange and Co-Simulation) from the generated C.

>>> from bondgraph.export.fmu import export_fmu
>>> info = export_fmu(graph, "msd.fmu", kind="both")      # doctest: +SKIP

See :func:`~bondgraph.export.fmu.build.export_fmu`.
"""

from .build import KINDS, FMUInfo, export_fmu, platform_folder

__all__ = ["export_fmu", "FMUInfo", "KINDS", "platform_folder"]
