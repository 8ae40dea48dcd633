# SPDX-License-Identifier: GPL-3.0-or-later
"""Loads demcal's XDMF files with ParaView's reader (run by check_paraview.sh under pvpython)."""
import os
import sys

from paraview import servermanager as sm
from paraview.simple import UpdatePipeline, XDMFReader

root, snapshots = sys.argv[1], int(sys.argv[2])
failures = []


def check(path, steps, point_arrays=(), cell_arrays=(), min_points=1, min_cells=0):
    r = XDMFReader(FileNames=[os.path.join(root, path)])
    r.UpdatePipelineInformation()
    times = list(r.TimestepValues) if r.TimestepValues else []
    if steps is not None and len(times) != steps:
        failures.append(f"{path}: {len(times)} time steps, expected {steps}")
    if len(set(times)) != len(times):
        failures.append(f"{path}: repeated time values")
    last = times[-1] if times else 0.0
    UpdatePipeline(time=last, proxy=r)
    data = sm.Fetch(r)
    block = data.GetBlock(0) if data.IsA("vtkMultiBlockDataSet") else data
    n_points, n_cells = block.GetNumberOfPoints(), block.GetNumberOfCells()
    if n_points < min_points or n_cells < min_cells:
        failures.append(f"{path}: {n_points} points, {n_cells} cells at t = {last}")
    for a in point_arrays:
        if block.GetPointData().GetArray(a) is None:
            failures.append(f"{path}: no point array {a}")
    for a in cell_arrays:
        if block.GetCellData().GetArray(a) is None:
            failures.append(f"{path}: no cell array {a}")
    print(f"{path}: {len(times)} time steps, {n_points} points, {n_cells} cells at t = {last:.4g}")


check("run/snapshots.xdmf", snapshots, ("radius", "velocity", "displacement", "id"), min_points=100)
check("run/snapshots_walls.xdmf", snapshots, (), ("wall",), min_points=8, min_cells=8)
check("run/snapshots_chains.xdmf", snapshots, (), ("normal_force",), min_points=20, min_cells=10)
check("box/fields_whole.xdmf", None, ("displacement", "u", "w", "valid", "max_shear", "volumetric"), min_points=20)
check("box/fields_front.xdmf", None, ("displacement", "w"), min_points=20)
check("piv/piv_grid.xdmf", 3, ("displacement", "w", "valid", "max_shear"), min_points=20)
if failures:
    print("\n".join(failures))
    sys.exit(1)
print("paraview: every file opens")
