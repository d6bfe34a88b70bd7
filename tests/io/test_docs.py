"""The API reference has every public module of the three packages, and the
public API is documented: every public function and method has a docstring
that names each of its parameters. (The Sphinx build itself, every warning an
error, and its search index: ``test_docs_build.py``, under ``slow``.)"""

import dataclasses
import glob
import importlib
import importlib.util
import inspect
import os
import pkgutil
import re


import background

ROOT = background.ROOT
#: The installed packages the reference covers (``components/`` and
#: ``models/`` install as the last two).
PACKAGES = ("bondgraph", "bondgraph_components", "bondgraph_models")

#: The public modules whose __all__ is the documented API. (bondgraph.cache.store
#: is being turned into a generic caching facility; it joins when that lands.)
PUBLIC = ["bondgraph.graph", "bondgraph.causality", "bondgraph.equations",
          "bondgraph.state_equations", "bondgraph.simulate", "bondgraph.checks",
          "bondgraph.resolve", "bondgraph.cases", "bondgraph.numeric.options",
          "bondgraph.numeric.static_c",
          "bondgraph.results", "bondgraph.plotting", "bondgraph.progress", "bondgraph.symbols",
          "bondgraph.cli", "bondgraph.export.latex", "bondgraph.export.python",
          "bondgraph.modelfile", "bondgraph.drawing", "bondgraph.drawing.layout",
          "bondgraph.numeric.model", "bondgraph.numeric.backends", "bondgraph.elements.storage",
          "bondgraph.elements.fields", "bondgraph.elements.twoports", "bondgraph_models.drillstring",
          "bondgraph_models.chains", "bondgraph_models.demo", "bondgraph_components.top_drive",
          "bondgraph_components.damping", "bondgraph_components.wall_contact",
          "bondgraph_components.top_support", "bondgraph.elements.signals",
          "bondgraph.analysis.sliding", "bondgraph_components.controllers", "bondgraph_models.stick_slip"]


def public_modules(packages=PACKAGES):
    """Every module and package of ``packages`` with no name component starting
    with ``_`` (so neither ``__main__`` nor private helpers), found on disk by
    :mod:`pkgutil` without importing any of them."""
    found = set()

    def walk(name, path):
        found.add(name)
        for info in pkgutil.iter_modules(path):
            if info.name.startswith("_"):
                continue
            if info.ispkg:
                walk(f"{name}.{info.name}", [os.path.join(info.module_finder.path, info.name)])
            else:
                found.add(f"{name}.{info.name}")

    for top in packages:
        spec = importlib.util.find_spec(top)
        assert spec is not None and spec.submodule_search_locations, f"{top} is not installed"
        walk(top, list(spec.submodule_search_locations))
    return found


def documented_modules(docs=os.path.join(ROOT, "docs")):
    """The modules named by an ``automodule`` directive in the reST under ``docs``."""
    directive = re.compile(r"^\s*\.\.\s+automodule::\s+(\S+)\s*$", re.MULTILINE)
    names = set()
    for path in glob.glob(os.path.join(docs, "**", "*.rst"), recursive=True):
        with open(path, encoding="utf-8") as fh:
            names.update(directive.findall(fh.read()))
    return names


def test_public_modules_are_found_on_disk():
    # The walk itself: faces, leaves and nested packages, and nothing private.
    found = public_modules()
    assert {"bondgraph", "bondgraph.analysis", "bondgraph.analysis.linearize",
            "bondgraph.export.fmu.build", "bondgraph_components.drillstring.section",
            "bondgraph_models", "bondgraph_models.drilling.options"} <= found
    assert not [m for m in found if any(p.startswith("_") for p in m.split("."))]
    assert {"bondgraph.__main__", "bondgraph._lazy", "bondgraph_models.drilling.__main__"} \
        .isdisjoint(found)


def test_every_public_module_is_in_the_reference():
    public, documented = public_modules(), documented_modules()
    missing = sorted(public - documented)
    assert missing == [], ("public modules without an automodule directive in docs/api/*.rst "
                           f"(add them to the reference): {missing}")
    unknown = sorted(documented - public)
    assert unknown == [], f"automodule directives naming no public module: {unknown}"


#: The element protocol (how an element states its laws to the equation layer),
#: documented once on :class:`bondgraph.elements.base.Element`; and the signal
#: protocol, documented once on :class:`bondgraph.elements.signals.Block`
#: (``signal_laws``, ``feedthrough``) and on the sensors' base class (``sensed``).
PROTOCOL = {"causal_rule", "laws", "expressions", "state_symbols", "symbol_renames", "renamed",
            "signal_laws", "feedthrough", "sensed"}


def _documented_parameters(doc, sections=("Parameters",)):
    """Names listed in numpydoc ``sections`` (``a, b : float`` too)."""
    lines = doc.splitlines()
    names, inside = set(), False
    for k, line in enumerate(lines):
        text = line.strip()
        if text in sections and k + 1 < len(lines) and set(lines[k + 1].strip()) == {"-"}:
            inside = True
            continue
        if inside:
            if k + 1 < len(lines) and lines[k + 1].strip() and set(lines[k + 1].strip()) == {"-"}:
                break                               # the next section
            if text and not line.startswith(" " * 8) and (":" in text or text.isidentifier()
                                                           or "," in text):
                head = text.split(":")[0]
                names |= {n.strip().lstrip("*") for n in head.split(",")}
    return names


def _public_callables(modules=PUBLIC):
    for name in modules:
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", ()):
            obj = getattr(module, attr)
            if getattr(obj, "__module__", name) != name:
                continue                            # documented where it is defined
            if inspect.isfunction(obj):
                yield f"{name}.{attr}", obj
            elif inspect.isclass(obj):
                yield f"{name}.{attr}", obj
                for meth_name, meth in vars(obj).items():
                    if inspect.isfunction(meth) and not meth_name.startswith("_") \
                            and meth_name not in PROTOCOL and meth.__module__ == name:
                        yield f"{name}.{attr}.{meth_name}", meth


def _undocumented_parameters(modules):
    missing = []
    for qualname, obj in _public_callables(modules):
        doc = inspect.getdoc(obj) or ""
        if not doc:
            missing.append(f"{qualname}: no docstring")
            continue
        target = obj.__init__ if inspect.isclass(obj) else obj
        try:
            params = [p for p in inspect.signature(target).parameters.values()
                      if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL,)]
        except (TypeError, ValueError):
            continue
        if inspect.isclass(obj) and target is object.__init__:
            continue
        if not params:
            continue
        listed = _documented_parameters(doc)
        if inspect.isclass(obj):
            listed |= _documented_parameters(inspect.getdoc(obj.__init__) or "")
            if dataclasses.is_dataclass(obj):        # fields are its attributes
                listed |= _documented_parameters(doc, ("Attributes",))
        absent = [p.name for p in params if p.name not in listed and not p.name.startswith("_")
                  and f"**{p.name}" not in doc and p.name not in ("kwargs",)]
        if absent:
            missing.append(f"{qualname}: parameters {absent} not in a Parameters section")
    return missing


def test_every_public_function_documents_its_parameters():
    missing = _undocumented_parameters(PUBLIC)
    assert missing == [], "\n".join(missing)


def test_the_analysis_api_documents_its_parameters():
    # Not yet in PUBLIC: its functions still lack type hints.
    missing = _undocumented_parameters(["bondgraph.analysis.linearize",
                                        "bondgraph.analysis.port_hamiltonian"])
    assert missing == [], "\n".join(missing)


def _unhinted(modules=PUBLIC):
    """The public callables of ``modules`` missing a parameter's or the return's hint."""
    unhinted = []
    for qualname, obj in _public_callables(modules):
        if inspect.isclass(obj) or qualname.rsplit(".", 1)[-1] in PROTOCOL:
            continue
        sig = inspect.signature(obj)
        params = [p for p in sig.parameters.values() if p.name not in ("self", "cls")
                  and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        if any(p.annotation is p.empty for p in params) or (
                sig.return_annotation is sig.empty and obj.__name__ != "__init__"):
            unhinted.append(qualname)
    return unhinted


def test_public_functions_carry_type_hints():
    unhinted = _unhinted()
    assert unhinted == [], "\n".join(unhinted)


def test_element_constructors_list_their_parameters():
    # The class docstring is what ``help(Se)`` and the reference show first.
    import bondgraph.elements as elements
    missing = []
    for name in elements.__all__:
        cls = getattr(elements, name)
        if not inspect.isclass(cls) or cls.__init__ is object.__init__:
            continue
        params = [p.name for p in inspect.signature(cls.__init__).parameters.values()
                  if p.name != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        absent = [p for p in params if p not in _documented_parameters(inspect.getdoc(cls))]
        if absent:
            missing.append(f"{name}: {absent}")
    assert missing == [], "element classes whose docstring's Parameters section lacks " \
        + "; ".join(missing)
