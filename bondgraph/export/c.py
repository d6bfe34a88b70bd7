"""Standalone C source and header of the right-hand side, usable outside Python.

The source needs only the C standard library (``<math.h>``, ``<string.h>``)
and compiles with ``cc -std=c99 -c -Wall -Werror``; link with ``-lm``. The
states, inputs and parameters (with their defaults) are listed, by index, in
the comments of both files. See :mod:`bondgraph.numeric.ccode` for the
calling convention and the staged form.

Examples
--------
>>> src, hdr = to_c(eqs, prefix="msd")                       # doctest: +SKIP
>>> open("msd.c", "w").write(src); open("msd.h", "w").write(hdr)  # doctest: +SKIP
"""

from ..numeric.ccode import c_header, c_source
from ..numeric.codegen import safe_identifier

__all__ = ["to_c"]


def to_c(eqs, prefix=None, jacobian=True):
    """C source and header of ``eqs``.

    Parameters
    ----------
    eqs : StateEquations
    prefix : str, optional
        Prefix of the exported names (default: the model's name, made an
        identifier). Functions are ``PREFIX_rhs``, ``PREFIX_jacobian`` and
        ``PREFIX_sizes``; sizes are the macros ``PREFIX_NX``... in upper case.
    jacobian : bool
        Also export ``PREFIX_jacobian`` (analytic; row-major ``n × n``).

    Returns
    -------
    (str, str)
        ``(c_source, header)``. The source does not include the header, so it
        compiles alone; include the header from the code that calls it.
    """
    prefix = safe_identifier(prefix or eqs.name).lstrip("_") or "model"
    return c_source(eqs, prefix=prefix, jacobian=jacobian), c_header(eqs, prefix, jacobian)
