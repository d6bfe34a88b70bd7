"""Build an FMI 2.0 or FMI 3.0 FMU from state equations: generate C, compile it
with the system C compiler, zip it with its ``modelDescription.xml``.

The ``.fmu`` is written atomically (:func:`bondgraph.results.atomic_write`):
a failed generation or compilation leaves nothing at the destination, and an
existing file there is replaced only by a complete FMU.
"""

import hashlib
import io
import os
import platform
import struct
import subprocess
import tempfile
import time
import uuid
import zipfile
from dataclasses import dataclass

from ...exceptions import ExportError, MissingSymbolError, ParameterError
from ...numeric.ccode import _block, _CPrinter, _jacobian_kind, c_source, c_symbol_table
from ...numeric.codegen import check_symbols, safe_identifier
from ...numeric.integrators import loops_glue
from ...numeric.static_c import c_file
from .description import Variable, check_xml_text, model_description
from .description_fmi3 import build_description_fmi3, model_description_fmi3
from .fmi2_c import fmi2_source
from .fmi3_c import fmi3_source
from .partials_c import exact_partials, partials_c
from .structure import dependencies

__all__ = ["export_fmu", "FMUInfo", "KINDS", "FMI_VERSIONS", "platform_folder"]

#: FMU kinds: Model Exchange, Co-Simulation, or one FMU with both interfaces.
KINDS = ("me", "cs", "both")

#: The FMI versions :func:`export_fmu` writes.
FMI_VERSIONS = ("2.0", "3.0")


@dataclass(frozen=True)
class FMUInfo:
    """What :func:`export_fmu` built.

    Attributes
    ----------
    path : str
    kind : str
    fmi_version : str
    identifier : str
        The FMU's model identifier (name of its shared library).
    guid : str
        FMI 2.0 ``guid``, FMI 3.0 ``instantiationToken``.
    variables : tuple of str
        Names in value-reference order (FMI 3.0 adds ``time`` after them).
    build_time : float
        Seconds spent generating, compiling and zipping.
    """
    path: str
    kind: str
    fmi_version: str
    identifier: str
    guid: str
    variables: tuple
    build_time: float


#: FMI 3.0 architecture names (standard, section 2.5.1.4 "Platform Tuple
#: Definition") by ``platform.machine()``.
_FMI3_ARCH = {"x86_64": "x86_64", "amd64": "x86_64", "i386": "x86", "i686": "x86",
              "x86": "x86", "aarch64": "aarch64", "arm64": "aarch64", "armv7l": "aarch32",
              "riscv64": "riscv64", "ppc64le": "ppc64", "ppc64": "ppc64"}


def platform_folder(fmi_version="2.0"):
    """The binaries folder of this platform.

    Parameters
    ----------
    fmi_version : {"2.0", "3.0"}
        FMI 2.0: ``linux64``, ``darwin64``, ``win64`` (32-bit: ``...32``);
        FMI 3.0: the platform tuple ``<arch>-<sys>``, e.g. ``x86_64-linux``,
        ``aarch64-darwin``, ``x86_64-windows``.

    Returns
    -------
    str
    """
    system = platform.system()
    name = {"Linux": "linux", "Darwin": "darwin", "Windows": "win"}.get(system)
    if name is None:
        raise ExportError(f"FMU export: platform {system!r} has no FMI {fmi_version} "
                          f"binaries folder; expected Linux, Darwin or Windows")
    if fmi_version == "2.0":
        return f"{name}{8 * struct.calcsize('P')}"
    machine = platform.machine()
    arch = _FMI3_ARCH.get(machine.lower())
    if arch is None:
        raise ExportError(f"FMU export: machine {machine!r} has no FMI 3.0 architecture "
                          f"name; expected one of {sorted(set(_FMI3_ARCH))}")
    return f"{arch}-{'windows' if name == 'win' else name}"


def _equations(model):
    from ...equations import derive_equations
    from ...state_equations import StateEquations
    if isinstance(model, StateEquations):
        return model
    if hasattr(model, "flatten"):
        return derive_equations(model)
    raise ParameterError(f"export_fmu: cannot export {model!r}; expected a BondGraph or "
                         f"StateEquations")


def _outputs(eqs, outputs):
    if outputs is None:
        flat = getattr(eqs.causality, "graph", None)
        names = [n for n in getattr(flat, "outputs", {}) if n in eqs.outputs]
        return names + ["H"]
    names = [outputs] if isinstance(outputs, str) else list(outputs)
    from ...analysis.staged import unknown_output_message
    for n in names:
        if n != "H" and n not in eqs.outputs:
            raise MissingSymbolError(unknown_output_message(eqs, n))
    return names


def _outputs_c(eqs, names):
    """``bg_fmu_outputs``: the named outputs after the stages are solved."""
    exprs = [eqs.energy if n == "H" else eqs.outputs[n] for n in names]
    check_symbols(eqs, exprs, "the outputs")
    nv = len(eqs.velocities)
    lines = ["static int bg_fmu_outputs(double t, const double *x, const double *u, "
             "const double *p, double *z, double *y)", "{",
             "    (void)t; (void)x; (void)u; (void)p; (void)z; (void)y;"]
    if nv:
        lines += [f"    double v[{nv}];",
                  "    const int rc = bg_velocities(t, x, u, p, z, v);",
                  "    if (rc) return rc;"]
    lines += _block(exprs, c_symbol_table(eqs), _CPrinter(), [f"y[{i}]" for i in range(len(exprs))],
                    tag="o")
    lines += ["    return BG_OK;", "}"]
    return "\n".join(lines)


def _check_destination(path):
    path = os.fspath(path)
    if not path.endswith(".fmu"):
        raise ParameterError(f"export_fmu: path {path!r}; expected a file name ending in .fmu")
    directory = os.path.dirname(os.path.abspath(path)) or "."
    if os.path.isdir(path):
        raise ExportError(f"cannot write the FMU to {path!r}: it is a directory")
    probe = directory
    while not os.path.exists(probe):
        parent = os.path.dirname(probe)
        if parent == probe:
            break
        probe = parent
    if not os.path.isdir(probe):
        raise ExportError(f"cannot write the FMU to {path!r}: {probe!r} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ExportError(f"cannot write the FMU to {path!r}: the directory {probe!r} is not "
                          f"writable")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise ExportError(f"cannot write the FMU to {path!r}: the file exists and is not "
                          f"writable")
    return path


def export_fmu(model, path, kind="both", outputs=None, params=None, x0=None, units=None,
               description=None, cc=None, cflags=("-O2", "-std=c99", "-fPIC", "-shared"),
               stop_time=None, fmi_version="2.0", descriptions=None):
    """Export a model as an FMI 2.0 or FMI 3.0 FMU for this platform.

    Parameters
    ----------
    model : BondGraph or StateEquations
    path : str or os.PathLike
        Destination ``*.fmu``; written atomically.
    kind : {"me", "cs", "both"}
        Model Exchange, Co-Simulation (stepping with the library's compiled
        RK45 loop), or one FMU offering both (default).
    outputs : sequence of str, optional
        Output variables: names in ``eqs.outputs`` or ``"H"``. Default: the
        graph's declared outputs and the stored energy ``H``.
    params : dict, optional
        Parameter start values overriding the defaults (every parameter
        needs one: the FMU's parameters are tunable with these starts).
    x0 : dict, optional
        State start values by name (default 0).
    units : dict, optional
        ``{variable name: unit string}`` for the description (states,
        inputs, parameters, outputs; a derivative gets ``unit/s`` unless
        given).
    description : str, optional
        The model's description.
    descriptions : dict, optional
        ``{variable name: text}``: each variable's ``description``. A
        variable not given one is described by what its element says it is
        (:func:`bondgraph.metadata.from_graph`: "compliance of C:spring",
        "momentum of I:mass", an output's expression).
    cc : str, optional
        C compiler (default :func:`bondgraph.numeric.compiled.find_compiler`).
    stop_time : float, optional
        ``DefaultExperiment`` stop time.
    fmi_version : {"2.0", "3.0"}
        The standard's version (default 2.0). FMI 3.0 FMUs have ``Float64``
        variables, the independent variable ``time``, binaries in the
        platform-tuple folder (``binaries/x86_64-linux/``) and a
        ``sources/buildDescription.xml``.

    Returns
    -------
    FMUInfo

    Raises
    ------
    ExportError
        The destination cannot be written, or the C code does not compile
        (nothing is left at ``path``).
    """
    start = time.perf_counter()
    if kind not in KINDS:
        raise ParameterError(f"export_fmu: kind={kind!r}; expected one of {list(KINDS)}")
    if fmi_version not in FMI_VERSIONS:
        raise ParameterError(f"export_fmu: fmi_version={fmi_version!r}; expected one of "
                             f"{list(FMI_VERSIONS)}")
    path = _check_destination(path)
    eqs = _equations(model)
    from ...analysis.staged import check_supported
    check_supported(eqs, "FMU export")
    out_names = _outputs(eqs, outputs)
    units = dict(units or {})
    # Parameter start values.
    values = {s.name: v for s, v in eqs.defaults.items()}
    for k, v in (params or {}).items():
        key = getattr(k, "name", k)
        if key not in eqs.parameter_names:
            raise MissingSymbolError(f"export_fmu: '{eqs.name}' has no parameter '{key}'; its "
                                     f"parameters are {list(eqs.parameter_names)}")
        values[key] = v
    missing = [n for n in eqs.parameter_names if n not in values]
    if missing:
        raise MissingSymbolError(f"export_fmu: '{eqs.name}': no value for parameter(s) "
                                 f"{missing}; give them in params={{name: value}}")
    x_start = [0.0] * len(eqs.states)
    for k, v in (x0 or {}).items():
        if k not in eqs.state_names:
            raise MissingSymbolError(f"export_fmu: '{eqs.name}' has no state '{k}'; its states "
                                     f"are {list(eqs.state_names)}")
        x_start[eqs.state_names.index(k)] = _finite(eqs, "the start value of state", k, v)
    # Before the C compiler: a NaN start value printed as "nan" is no C.
    p_values = [_finite(eqs, "parameter", n, values[n]) for n in eqs.parameter_names]
    if stop_time is not None:
        stop_time = _finite(eqs, "the default experiment's", "stop_time", stop_time,
                            why="a time in the description")
        if stop_time <= 0:
            raise ParameterError(f"export_fmu: stop_time = {stop_time!r}; expected a time > 0")
    model_name = check_xml_text(eqs.name, "the model name")
    for k, u in units.items():
        check_xml_text(u, f"units[{k!r}]")
    texts = _descriptions(eqs, descriptions)
    if description is not None:
        check_xml_text(description, "description")

    identifier = _identifier(eqs.name)
    # The analytic Jacobian where the model gets one (directional derivatives
    # d(der x)/dx); otherwise none: a finite-difference Jacobian would cost 2n
    # right-hand sides where a difference along the seed costs two.
    jac_analytic = _jacobian_kind(eqs, "auto") == "analytic"
    model_c = c_source(eqs, prefix="bg", jacobian="analytic" if jac_analytic else False)
    outputs_c = _outputs_c(eqs, out_names)
    out_exprs = [eqs.energy if n == "H" else eqs.outputs[n] for n in out_names]
    # Explicit models: the inputs' and outputs' partial derivatives exact too.
    partials = partials_c(eqs, out_exprs) if exact_partials(eqs, jac_analytic) else None
    digest = uuid.uuid5(uuid.NAMESPACE_URL, "bondgraph:" + identifier + ":" + model_c
                        + outputs_c + (partials or "")
                        + repr((p_values, x_start, kind, fmi_version)))
    guid = "{" + str(digest) + "}"
    interface = fmi2_source if fmi_version == "2.0" else fmi3_source
    source = (model_c + loops_glue(eqs, jacobian=jac_analytic) + c_file("rk45.c")
              + interface(guid, kind, p_values, x_start, outputs_c, len(out_names),
                        jac_analytic=jac_analytic, partials_c=partials))

    variables, vr = [], 0
    for i, s in enumerate(eqs.state_names):
        variables.append(Variable(s, vr, "local", initial="exact", start=x_start[i],
                                  unit=units.get(s), description=texts.get(s, "state")))
        vr += 1
    for s in eqs.state_names:
        u = units.get(f"der({s})") or (_per_second(units[s]) if s in units else None)
        desc = texts.get(f"der({s})", f"time derivative of {s}")
        variables.append(Variable(f"der({s})", vr, "local", derivative=s, unit=u,
                                  description=desc))
        vr += 1
    carried = {d.name: u.name for u, d in getattr(eqs, "input_derivatives", {}).items()}
    for s in eqs.input_names:
        desc = f"time derivative of the input '{carried[s]}'" if s in carried \
            else texts.get(s, "input")
        variables.append(Variable(s, vr, "input", start=0.0, unit=units.get(s),
                                  description=desc))
        vr += 1
    for s, value in zip(eqs.parameter_names, p_values):
        variables.append(Variable(s, vr, "parameter", variability="tunable", initial="exact",
                                  start=value, unit=units.get(s),
                                  description=texts.get(s, "parameter")))
        vr += 1
    for s in out_names:
        variables.append(Variable(s, vr, "output", initial="calculated", unit=units.get(s),
                                  description=texts.get(s, "output")))
        vr += 1
    names = [v.name for v in variables]
    deps = dict(zip([f"der({s})" for s in eqs.state_names] + out_names,
                    dependencies(eqs, list(eqs.rhs) + out_exprs)))
    # FMI 3.0 lists the independent variable "time" beside them.
    taken = names + (["time"] if fmi_version == "3.0" else [])
    dup = sorted({n for n in taken if taken.count(n) > 1})
    if dup:
        raise ParameterError(f"export_fmu: '{eqs.name}': variable names {dup} occur twice "
                             f"(an output named like a state or parameter); choose other "
                             f"outputs")
    from ...version import __version__
    experiment = {"startTime": 0.0, "tolerance": 1e-6}
    if stop_time is not None:
        experiment["stopTime"] = float(stop_time)
    tool = f"bondgraph {__version__}"
    description = description or f"bond-graph model '{eqs.name}'"
    extra = {}
    if fmi_version == "2.0":
        xml = model_description(model_name, identifier, guid, variables, kind, tool=tool,
                                description=description, source_file=f"{identifier}.c",
                                default_experiment=experiment, dependencies=deps)
    else:
        xml = model_description_fmi3(model_name, identifier, guid, variables, vr, kind,
                                     tool=tool, description=description,
                                     default_experiment=experiment, dependencies=deps)
        extra["sources/buildDescription.xml"] = build_description_fmi3(identifier,
                                                                       f"{identifier}.c")

    folder = platform_folder(fmi_version)
    ext = {"linux": ".so", "darwin": ".dylib", "win": ".dll",
           "windows": ".dll"}[folder.rstrip("0123456789").split("-")[-1]]
    with tempfile.TemporaryDirectory(prefix="bondgraph-fmu-") as tmp:
        src = os.path.join(tmp, f"{identifier}.c")
        lib = os.path.join(tmp, identifier + ext)
        with open(src, "w") as fh:
            fh.write(source)
        _compile(src, lib, cc, cflags)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("modelDescription.xml", xml)
            zf.write(lib, f"binaries/{folder}/{identifier}{ext}")
            zf.writestr(f"sources/{identifier}.c", source)
            for member, text in extra.items():
                zf.writestr(member, text)
    from ...results import atomic_write
    try:
        with atomic_write(path, "wb") as fh:
            fh.write(buf.getvalue())
    except OSError as exc:
        raise ExportError(f"cannot write the FMU to {path!r}: {exc}") from exc
    return FMUInfo(path=path, kind=kind, fmi_version=fmi_version, identifier=identifier,
                   guid=guid,
                   variables=tuple(names), build_time=time.perf_counter() - start)


def _per_second(unit):
    """The unit of a rate of change: ``m`` -> ``m/s``, ``m/s`` -> ``m/s^2``."""
    if unit.endswith("/s"):
        return unit + "^2"
    return "1/s" if unit in ("-", "1") else f"{unit}/s"


def _descriptions(eqs, given):
    """Variable name -> description: ``given``, then what the graph's
    elements say (:func:`bondgraph.metadata.from_graph`)."""
    from ...metadata import from_graph
    flat = getattr(getattr(eqs, "causality", None), "graph", None)
    out = {k: m.description for k, m in from_graph(flat).items()} if flat is not None \
        else {"H": "stored energy"}
    for k, text in (given or {}).items():
        out[k] = check_xml_text(text, f"descriptions[{k!r}]")
    return out


#: Longest model identifier: it names the C file and the library in a
#: temporary folder and in the FMU (file names have at most 255 bytes).
MAX_IDENTIFIER = 64


def _identifier(name):
    """The FMU's ``modelIdentifier``: the model name as a C identifier, a long
    one shortened to its start and a hash of the whole (distinct names stay
    distinct)."""
    ident = safe_identifier(name)
    if len(ident) <= MAX_IDENTIFIER:
        return ident
    digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()[:16]
    return f"{ident[:MAX_IDENTIFIER - 17]}_{digest}"


def _finite(eqs, what, name, value, why="the FMU's start values are C constants"):
    """``value`` as a finite float, else ParameterError naming it."""
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        number = None
    if number is None or number != number or number in (float("inf"), float("-inf")):
        raise ParameterError(f"export_fmu: '{eqs.name}': {what} '{name}' = {value!r:.40}; "
                             f"expected a finite number ({why})")
    return number


def _compile(src, lib, cc, cflags):
    from ...numeric.compiled import find_compiler
    cc = cc or find_compiler()
    if cc is None:
        raise ExportError("FMU export needs a C compiler; none found (looked for "
                          "$BONDGRAPH_CC, $CC, cc, gcc, clang). Install one (e.g. gcc)")
    try:
        proc = subprocess.run([cc, *cflags, "-fvisibility=hidden", "-o", lib, src, "-lm"],
                              capture_output=True, text=True)
    except OSError as exc:
        raise ExportError(f"FMU export: running the C compiler {cc!r} failed: {exc}") from exc
    if proc.returncode != 0:
        raise ExportError(f"FMU export: compiling the generated C code failed ({cc}); no FMU "
                          f"was written:\n{proc.stderr[-4000:]}")
