# SPDX-License-Identifier: GPL-3.0-or-later
"""Loads demcal's XDMF files with ParaView's readers (run by check_paraview.sh under pvpython): every
time step of every file with the XDMF Reader (the one README names) and with both Xdmf3 readers
(Xdmf3ReaderS, pvpython's default, and Xdmf3ReaderT). Each reader runs in a process of its own, so
that a reader that crashes (the XDMF Reader did on a step with no contact) fails the check by name.
Particles must have one cell each (the default Surface view draws cells), and walls must lie within
the domain (argument 3: its y range; a plane was drawn as a square larger than a periodic slab)."""
import json
import os
import subprocess
import sys

root, snapshots = sys.argv[1], int(sys.argv[2])
y_lo, y_hi = float(sys.argv[3]), float(sys.argv[4])
READERS = ("XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT")


def load_every_step(path, reader):
    """In this process: [(time, points, cells, point arrays, cell arrays, bounds)] of every step."""
    from paraview import servermanager as sm
    from paraview import simple

    make = getattr(simple, reader)
    r = make(FileNames=[path]) if reader == "XDMFReader" else make(FileName=[path])
    r.UpdatePipelineInformation()
    times = list(r.TimestepValues) if r.TimestepValues else [0.0]
    if reader != "XDMFReader":  # the Xdmf3 readers return nothing on a first Fetch at t = 0
        simple.UpdatePipeline(time=times[-1], proxy=r)
    steps = []
    for t in times:
        simple.UpdatePipeline(time=t, proxy=r)
        d = sm.Fetch(r)
        b = d.GetBlock(0) if d.IsA("vtkMultiBlockDataSet") else d
        pd, cd = b.GetPointData(), b.GetCellData()
        steps.append((t, b.GetNumberOfPoints(), b.GetNumberOfCells(),
                      [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())],
                      [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())], list(b.GetBounds())))
    return steps


if len(sys.argv) > 5:  # the child: one file, one reader
    print(json.dumps(load_every_step(sys.argv[5], sys.argv[6])))
    sys.exit(0)

failures = []


def check(path, steps, point_arrays=(), cell_arrays=(), min_points=1, min_cells=0, vertex_cells=False,
          within_y=False):
    full = os.path.join(root, path)
    for reader in READERS:
        p = subprocess.run(["pvpython", "--force-offscreen-rendering", __file__, root, str(snapshots), str(y_lo),
                            str(y_hi), full, reader], capture_output=True, text=True)
        if p.returncode != 0:
            failures.append(f"{path} ({reader}): the reader ended with status {p.returncode}: {p.stderr[-300:]}")
            continue
        got = json.loads(p.stdout.strip().splitlines()[-1])
        times = [s[0] for s in got]
        if steps is not None and len(times) != steps:
            failures.append(f"{path} ({reader}): {len(times)} time steps, expected {steps}")
        if len(set(times)) != len(times):
            failures.append(f"{path} ({reader}): repeated time values")
        t, n_points, n_cells, pa, ca, _ = got[-1]
        if n_points < min_points or n_cells < min_cells:
            failures.append(f"{path} ({reader}): {n_points} points, {n_cells} cells at t = {t}")
        failures.extend(f"{path} ({reader}): no point array {a}" for a in point_arrays if a not in pa)
        failures.extend(f"{path} ({reader}): no cell array {a}" for a in cell_arrays if a not in ca)
        for t, n_points, n_cells, _, _, bounds in got:
            if vertex_cells and n_cells != n_points:
                failures.append(f"{path} ({reader}): {n_points} particles but {n_cells} cells at t = {t}")
            if within_y and n_cells and (bounds[2] < y_lo - 1e-9 or bounds[3] > y_hi + 1e-9):
                failures.append(f"{path} ({reader}): walls over y [{bounds[2]:.4g}, {bounds[3]:.4g}] beyond the "
                                f"domain's [{y_lo:.4g}, {y_hi:.4g}] at t = {t}")
        print(f"{path} ({reader}): {len(times)} time steps, every one read; {n_points} points, {n_cells} cells "
              f"at t = {t:.4g}")


check("run/snapshots.xdmf", snapshots, ("radius", "velocity", "displacement", "id"), min_points=100,
      vertex_cells=True)
check("run/snapshots_walls.xdmf", snapshots, (), ("wall",), min_points=8, min_cells=8, within_y=True)
check("run/snapshots_chains.xdmf", snapshots, (), ("normal_force",), min_points=20, min_cells=10)
check("box/fields_whole.xdmf", None, ("displacement", "u", "w", "valid", "max_shear", "volumetric"), min_points=20)
check("box/fields_front.xdmf", None, ("displacement", "w"), min_points=20)
check("piv/piv_grid.xdmf", 3, ("displacement", "w", "valid", "max_shear"), min_points=20)
if failures:
    print("\n".join(failures))
    sys.exit(1)
print("paraview: every step of every file opens in every reader")
