"""The wells modules' public API documents every parameter (numpydoc) and carries
type hints: the checks of ``tests/io/test_docs.py``, run on these modules."""

import importlib.util
import inspect
import os

_SPEC = importlib.util.spec_from_file_location(
    "_docs_checks", os.path.join(os.path.dirname(__file__), os.pardir, "io", "test_docs.py"))
docs = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(docs)

MODULES = ["bondgraph_components.wells.trajectory", "bondgraph_components.wells.survey",
           "bondgraph_components.wells.profiles", "bondgraph_components.wells.hole",
           "bondgraph_components.wells.torque_drag", "bondgraph_components.wells.buckling",
           "bondgraph_components.wells.plots"]


def test_wells_functions_document_their_parameters():
    missing = docs._undocumented_parameters(MODULES)
    assert missing == [], "\n".join(missing)


def test_wells_functions_carry_type_hints():
    unhinted = []
    for qualname, obj in docs._public_callables(MODULES):
        if inspect.isclass(obj):
            continue
        sig = inspect.signature(obj)
        params = [p for p in sig.parameters.values() if p.name not in ("self", "cls")
                  and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        if any(p.annotation is p.empty for p in params) or (
                sig.return_annotation is sig.empty and obj.__name__ != "__init__"):
            unhinted.append(qualname)
    assert unhinted == [], "\n".join(unhinted)


def test_wells_modules_are_in_the_reference():
    documented = docs.documented_modules()
    assert set(MODULES) | {"bondgraph_components.wells"} <= documented
