"""The wells modules' public API documents every parameter (numpydoc) and carries
type hints: the checks of ``tests/io/test_docs.py``, run on these modules."""

import importlib.util
import os

_SPEC = importlib.util.spec_from_file_location(
    "_docs_checks", os.path.join(os.path.dirname(__file__), os.pardir, "io", "test_docs.py"))
docs = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(docs)

MODULES = ["bondgraph_components.wells.trajectory", "bondgraph_components.wells.survey",
           "bondgraph_components.wells.profiles", "bondgraph_components.wells.hole",
           "bondgraph_components.wells.torque_drag", "bondgraph_components.wells.buckling",
           "bondgraph_components.wells.plots", "bondgraph_components.wells.wellfile",
           "bondgraph_components.wells.units", "bondgraph_models.drilling.well",
           "bondgraph_models.drilling.torque_drag"]


def test_wells_functions_document_their_parameters():
    missing = docs._undocumented_parameters(MODULES)
    assert missing == [], "\n".join(missing)


def test_wells_functions_carry_type_hints():
    unhinted = docs._unhinted(MODULES)
    assert unhinted == [], "\n".join(unhinted)


def test_wells_modules_are_in_the_reference():
    documented = docs.documented_modules()
    assert set(MODULES) | {"bondgraph_components.wells"} <= documented
