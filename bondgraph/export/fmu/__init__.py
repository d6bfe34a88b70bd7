"""FMI 2.0 and FMI 3.0 FMU export (Model Exchange and Co-Simulation) from the
generated C.

>>> from bondgraph.export.fmu import export_fmu
>>> info = export_fmu(graph, "msd.fmu", kind="both")      # doctest: +SKIP
>>> info = export_fmu(graph, "msd3.fmu", fmi_version="3.0")   # doctest: +SKIP

See :func:`~bondgraph.export.fmu.build.export_fmu`.
"""

from .build import FMI_VERSIONS, KINDS, FMUInfo, export_fmu, platform_folder

__all__ = ["export_fmu", "FMUInfo", "KINDS", "FMI_VERSIONS", "platform_folder"]
