"""Shared command line of the gallery examples: ``--out DIR`` (default out/<name>)."""

import argparse
import os


def output_dir(name, description, argv=None):
    """Parse ``--out`` and return the (created) output directory."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--out", default=os.path.join("out", name),
                        help=f"output directory (default out/{name})")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    return args.out
