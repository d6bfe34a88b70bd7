"""Shared command line of the gallery examples: ``--out DIR`` (default out/<name>)."""

import argparse
import os


def first_paragraph(doc):
    """The first paragraph of a docstring as one line: the ``--help`` text (its
    first line alone stops mid-sentence)."""
    return " ".join((doc or "").strip().split("\n\n")[0].split())


def output_dir(name, description, argv=None):
    """Parse ``--out`` and return the (created) output directory."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--out", default=os.path.join("out", name),
                        help=f"output directory (default out/{name})")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    return args.out


def study_arguments(name, description, argv=None, size=20, extra=()):
    """Parse the options of the parameter-study examples: ``--out``, ``--size``
    (points per axis, or samples), ``--jobs``, ``--scheduler`` (a Dask address)
    and ``--restart`` (discard an earlier study in --out instead of resuming it).
    ``extra`` holds ``(flag, kwargs)`` pairs of further options."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--out", default=os.path.join("out", name),
                        help=f"output directory (default out/{name})")
    parser.add_argument("--size", type=int, default=size,
                        help=f"points per axis or samples (default {size})")
    parser.add_argument("--jobs", type=int, help="local processes (default one per core)")
    parser.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:8786)")
    parser.add_argument("--restart", action="store_true",
                        help="discard an earlier study in --out instead of resuming it")
    for flag, kwargs in extra:
        parser.add_argument(flag, **kwargs)
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    study = os.path.join(args.out, "study")
    if args.restart and os.path.isdir(study):
        import shutil
        shutil.rmtree(study)
    args.study = study
    return args
