"""The example notebooks run top to bottom in a Jupyter kernel (so they cannot
rot); each checks its own numbers (static deflection, Ritz twist) in a cell.

The two notebooks run at the same time, each in its own process and kernel,
so that the pair costs about as much wall time as the longer one.
"""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NOTEBOOKS = ["quickstart.ipynb", "drillstring.ipynb"]

# Executes one notebook (argv[1]) with nbclient in a kernel talking over IPC
# (no TCP port), and prints the output types of every code cell as JSON.
_RUNNER = """
import json, sys
import nbformat
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient
nb = nbformat.read(sys.argv[1], as_version=4)
km = KernelManager(kernel_name="python3", transport="ipc", ip=sys.argv[2])
NotebookClient(nb, km=km, timeout=600, resources={"metadata": {"path": sys.argv[3]}}).execute()
print(json.dumps([[sorted(o.get("data", {})) or o["output_type"] for o in c.outputs]
                  for c in nb.cells if c.cell_type == "code"]))
"""


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    tmp = tmp_path_factory.mktemp("notebooks")
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
               BONDGRAPH_CACHE_DIR=str(tmp / "cache"))
    procs = {name: subprocess.Popen(
        [sys.executable, "-c", _RUNNER, os.path.join(ROOT, "examples", name),
         str(tmp / f"{name}.ipc"), str(tmp)],
        env=env, cwd=str(tmp), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for name in NOTEBOOKS}
    out = {}
    for name, proc in procs.items():
        stdout, stderr = proc.communicate(timeout=600)
        out[name] = (proc.returncode, stdout, stderr)
    return out


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_runs_and_shows_its_figures(executed, name):
    status, stdout, stderr = executed[name]
    assert status == 0, stderr[-3000:]
    cells = json.loads(stdout.strip().splitlines()[-1])
    shown = [kind for cell in cells for out in cell for kind in
             (out if isinstance(out, list) else [out])]
    # plot() shows itself as one PNG (no %matplotlib inline); graphs as SVG.
    assert "image/png" in shown and "image/svg+xml" in shown
    assert "error" not in shown


def test_notebooks_are_stored_without_outputs():
    for name in NOTEBOOKS:
        with open(os.path.join(ROOT, "examples", name), encoding="utf-8") as fh:
            nb = json.load(fh)
        assert all(not c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code"), name
