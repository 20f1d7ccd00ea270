"""The notebooks in docs/ run from top to bottom on the stored sweep (docs/data), so they never rot.

The notebooks are stored executed, with their figures (docs/data/execute_notebooks.py).
Each notebook is executed again here by nbclient in a fresh ``python3`` kernel (the
ipykernel of this environment: jupyter_client starts it with this
interpreter), with docs/ as its working directory as when a user opens it,
and its figure files written to a temporary folder (``RAILMODEL_NOTEBOOK_OUT``).
A cell that raises fails the test with the cell's traceback. The notebooks
simulate nothing: both together take about 15 s (docs/data/README.md).
"""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

DOCS = Path(__file__).resolve().parents[1] / "docs"
#: notebook -> figures it shows (inline plots and the PNG files of railmodel.plots it displays)
FIGURES = {
    # coupler forces, 2 x coupler spectra, wheel-force time histories, eigenmodes, 2 x sweep maps
    "compare_couplers.ipynb": 7,
    # coupler angles along the turnout, quasi-static map, estimate over the braking coefficient
    "quick_assessment.ipynb": 3,
}
#: s allowed per cell (the slowest, the eigenmodes of both trains, takes a few seconds)
CELL_TIMEOUT = 180


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_notebook_is_stored_with_its_figures(name):
    """A user who opens a notebook sees its figures as stored: every code cell executed, in order, and the
    figures it shows (``python docs/data/execute_notebooks.py`` stores them)."""
    nb = nbformat.read(DOCS / name, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{name} has no code cell"
    counts = [c.execution_count for c in code]
    assert counts == list(range(1, len(code) + 1)), f"docs/{name}: not executed top to bottom ({counts}); run docs/data/execute_notebooks.py"
    images = [o for c in code for o in c.outputs if "image/png" in o.get("data", {})]
    assert len(images) == FIGURES[name], f"docs/{name} stores {len(images)} figures, expected {FIGURES[name]}"
    errors = [o for c in code for o in c.outputs if o.get("output_type") == "error"]
    assert not errors, f"docs/{name} stores an error output"
    # no path of the machine that executed it (the repository's own, a temporary folder)
    stored = nbformat.writes(nb)
    for machine_path in (str(DOCS.parent), "/tmp/"):
        assert machine_path not in stored, f"docs/{name} stores the machine path {machine_path}"


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_notebook_runs(name, tmp_path, monkeypatch):
    monkeypatch.setenv("RAILMODEL_NOTEBOOK_OUT", str(tmp_path))
    nb = nbformat.read(DOCS / name, as_version=4)
    NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                   resources={"metadata": {"path": str(DOCS)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == FIGURES[name], f"{name} showed {len(images)} figures, expected {FIGURES[name]}"
    written = list(tmp_path.rglob("*.png"))
    assert written, f"{name} wrote no figure file under RAILMODEL_NOTEBOOK_OUT"
    tables = [o for o in outputs if "text/html" in o.get("data", {})]
    assert tables, f"{name} showed no table"


def test_stored_time_series_are_those_of_the_stored_runs():
    """The reduced time series of docs/data give back the per-wheel maximum Y/Q (50 ms rule) of their run records.

    Reference: each run's own summary (``wheels[w].max_Y_Q``, evaluated by
    railmodel.simulation from ``evaluated_from_s`` on, in float64), against the 50 ms rule computed
    here by brute force (every window of 26 samples at 2 ms, its minimum, the largest of those),
    not by railmodel.evaluation. Tolerance: relative 1e-4, the stored Y and Q are float32 (7 digits).
    """
    import json

    import numpy as np
    import xarray as xr


    data = DOCS / "data"
    checked = 0
    for path in sorted((data / "time_series").glob("*.nc")):
        record = json.loads((data / "notebook_sweep" / "runs" / f"{path.stem}.json").read_text())
        summary = record["summary"]
        with xr.open_dataset(path, engine="scipy") as ds:
            t = ds["time"].values
            dt = 1.0 / ds.attrs["output_rate_hz"]
            # outputs are taken on converged steps: after a reduced step they stand up to a step off the grid
            assert summary["evaluated_from_s"] - 1e-9 <= t[0] < summary["evaluated_from_s"] + dt, path.name
            assert t[-1] == pytest.approx(summary["sim_time_s"], abs=dt), path.name  # the run's last output sample
            assert ds.sizes["coupler"] == 7, path.name
            if "Y" not in ds:
                continue
            Y, Q = ds["Y"].values.astype(float), ds["Q"].values.astype(float)
            # a wheel off its rail (Q <= 1 N) has no quotient: 0 (docs/method.md section 7)
            yq = np.where(Q > 1.0, Y / np.where(Q > 1.0, Q, 1.0), 0.0)
            k = int(round(summary["y_q_window_s"] / dt)) + 1  # samples spanning 50 ms, both ends included
            ours = np.lib.stride_tricks.sliding_window_view(yq, k, axis=0).min(axis=-1).max(axis=0)
            wheels = ds["wheel"].values
        theirs = np.array([np.nan if summary["wheels"][w]["max_Y_Q"] is None else summary["wheels"][w]["max_Y_Q"]
                           for w in wheels])
        np.testing.assert_allclose(ours, theirs, rtol=1e-4, atol=1e-6, err_msg=path.name)
        checked += 1
    assert checked == 2, "expected the turnout runs of both couplers with wheel forces in docs/data/time_series"
