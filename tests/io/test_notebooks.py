"""The example notebooks run top to bottom in a Jupyter kernel (so they cannot
rot); each checks its own numbers (static deflection, Ritz twist) in a cell.

Each notebook runs in its own process and kernel, started in the background
when collection ends (see ``background.py``), so that they run on the second
core while the rest of the suite runs.
"""

import json
import os

import pytest

import background

ROOT = background.ROOT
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


for _name in NOTEBOOKS:
    _tmp = background.scratch(_name)
    background.job(_name, "test_notebooks.py",
                   ["-c", _RUNNER, os.path.join(ROOT, "examples", _name),
                    os.path.join(_tmp, "kernel.ipc"), _tmp],
                   env={"BONDGRAPH_CACHE_DIR": os.path.join(_tmp, "cache")}, cwd=_tmp)


@pytest.fixture(scope="module")
def executed():
    pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    return {name: background.result(name) for name in NOTEBOOKS}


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
