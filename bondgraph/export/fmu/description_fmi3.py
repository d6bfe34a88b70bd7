"""``modelDescription.xml`` and ``sources/buildDescription.xml`` of an FMI 3.0
FMU (Model Exchange, Co-Simulation or both).

The same variables as FMI 2.0 (:mod:`bondgraph.export.fmu.description`), as
``<Float64>`` elements with their attributes on the element, plus the
independent variable ``time`` (value reference after the outputs, see
:mod:`bondgraph.export.fmu.core_c`). FMI 3.0 refers to variables by value
reference, not by index: a derivative's ``derivative`` attribute is its
state's value reference, and ``ModelStructure`` lists ``<Output>``,
``<ContinuousStateDerivative>`` and ``<InitialUnknown>`` (outputs and
derivatives; the states are known, their start values exact) by value
reference (FMI 3.0 standard, sections 2.4.7 "Definition of Model Variables"
and 2.4.8 "Model Structure"); outputs and derivatives carry the states and
inputs they depend on (``dependencies``).
"""

import xml.etree.ElementTree as ET

from .description import (dependency_attribute, root_element, units_and_experiment,
                          variable_attributes, xml_text)

__all__ = ["model_description_fmi3", "build_description_fmi3"]


def model_description_fmi3(model_name, identifier, token, variables, time_vr, kinds, tool,
                           description="", default_experiment=None, dependencies=None):
    """The XML text.

    Parameters
    ----------
    model_name, identifier, token : str
        ``token`` is the ``instantiationToken``.
    variables : list of Variable
        In value-reference order.
    time_vr : int
        Value reference of the independent variable ``time``.
    kinds : {"me", "cs", "both"}
    tool : str
        ``generationTool``.
    default_experiment : dict, optional
        ``startTime``, ``stopTime``, ``tolerance``.
    dependencies : dict, optional
        ``{unknown name: [known names]}`` of the outputs and derivatives (see
        :func:`~bondgraph.export.fmu.description.model_description`).
    """
    root = root_element("3.0", model_name, {"instantiationToken": token}, description, tool)
    # FMU state (serialisable) and directional derivatives; no events, no
    # adjoint derivatives: the defaults of the other capability flags (false).
    caps = {"canGetAndSetFMUState": "true", "canSerializeFMUState": "true",
            "providesDirectionalDerivatives": "true"}
    if kinds in ("me", "both"):
        ET.SubElement(root, "ModelExchange", {"modelIdentifier": identifier,
                                              "needsCompletedIntegratorStep": "false",
                                              **caps})
    if kinds in ("cs", "both"):
        ET.SubElement(root, "CoSimulation", {"modelIdentifier": identifier,
                                             "canHandleVariableCommunicationStepSize": "true",
                                             "hasEventMode": "false", **caps})
    units_and_experiment(root, variables, default_experiment)
    mv = ET.SubElement(root, "ModelVariables")
    ET.SubElement(mv, "Float64", {"name": "time", "valueReference": str(time_vr),
                                  "causality": "independent", "variability": "continuous",
                                  "description": "simulation time"})
    vr_of = {v.name: v.vr for v in variables}
    for v in variables:
        attrs, typed = variable_attributes(v, vr_of.get(v.derivative))
        ET.SubElement(mv, "Float64", {**attrs, **typed})
    ms = ET.SubElement(root, "ModelStructure")
    outputs = [v.vr for v in variables if v.causality == "output"]
    derivs = [v.vr for v in variables if v.derivative is not None]
    name_of = {v.vr: v.name for v in variables}
    for tag, refs, deps in (("Output", outputs, dependencies),
                            ("ContinuousStateDerivative", derivs, dependencies),
                            ("InitialUnknown", sorted(outputs + derivs), None)):
        for r in refs:
            ET.SubElement(ms, tag, {"valueReference": str(r),
                                    **dependency_attribute(deps, name_of[r], vr_of)})
    return xml_text(root)


def build_description_fmi3(identifier, source_file):
    """``sources/buildDescription.xml``: one C99 source and the maths library."""
    root = ET.Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    config = ET.SubElement(root, "BuildConfiguration", {"modelIdentifier": identifier})
    files = ET.SubElement(config, "SourceFileSet", {"language": "C99"})
    ET.SubElement(files, "SourceFile", {"name": source_file})
    ET.SubElement(config, "Library", {"name": "m", "description": "the C maths library"})
    return xml_text(root)
