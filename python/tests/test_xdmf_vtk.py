"""snapshots.xdmf read by a real XDMF reader: VTK's vtkXdmfReader
(vtkIOXdmf2, the reader ParaView offers for XDMF 2/3 files).  A short
khsph-run's XDMF must give every snapshot as a time step, with the snapshot's
point count, every field as a point array, and the values of the HDF5 data.
Skipped where vtk cannot be installed (scripts/test.sh tries)."""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import khsph

vtk_xdmf = pytest.importorskip("vtkmodules.vtkIOXdmf2",
                               reason="vtk is not installed (pip install vtk)")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonExecutionModel import (  # noqa: E402
    vtkStreamingDemandDrivenPipeline as Pipeline)

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("KHSPH_BUILD", ROOT / "build"))


def test_vtk_reads_every_snapshot(tmp_path):
    run = BUILD / "tools" / "khsph-run"
    if not run.exists():
        pytest.fail(f"{run} is missing: build first")
    case = tmp_path / "case.ini"
    case.write_text("nx = 16\nri_carrier = sigma\nrichardson = 0.2\nt_star_end = 0.1\n"
                    "snapshot_every = 0.04\ndye = 1\ndye_thickness = 0.05\n")  # every field
    out = tmp_path / "run"
    subprocess.run([str(run), str(case), "--quiet", "--out", str(out)], check=True,
                   env=dict(os.environ, OMP_WAIT_POLICY="PASSIVE"))
    names = json.loads((out / "summary.json").read_text())["snapshots"]
    snaps = [khsph.Snapshot.read(out / n) for n in names]
    assert len(snaps) == 4  # t* = 0, the first steps past 0.04 and 0.08, and 0.1

    reader = vtk_xdmf.vtkXdmfReader()
    reader.SetFileName(str(out / "snapshots.xdmf"))
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(Pipeline.TIME_STEPS())
    assert np.allclose(times, [s.t_star for s in snaps], rtol=0, atol=1e-12)
    for t, snap in zip(times, snaps):
        reader.UpdateTimeStep(t)
        grid = reader.GetOutputDataObject(0)
        assert grid.GetNumberOfPoints() == len(snap)
        pts = vtk_to_numpy(grid.GetPoints().GetData())
        assert np.array_equal(pts[:, 0], snap.field("x"))
        assert np.array_equal(pts[:, 1], snap.field("y"))
        data = grid.GetPointData()
        arrays = {data.GetArrayName(i) for i in range(data.GetNumberOfArrays())}
        assert arrays == set(khsph.FIELDS) - {"x", "y"}
        for name in arrays:
            assert np.array_equal(vtk_to_numpy(data.GetArray(name)), snap.field(name)), name
