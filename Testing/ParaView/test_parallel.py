# SPDX-License-Identifier: BSD-3-Clause
"""Run as  mpiexec -n 2 pvbatch --symmetric test_parallel.py ...: every rank
renders its piece with the Cell Projection Volume, IceT's ordered
compositing blends them, and the image matches both the 1-rank image of
test_representation.py and the Bunyk ray-cast baseline."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cpv_common as cp  # noqa: E402


def main():
    args, view, rep = cp.start(globals())
    failures = []
    checks = 0
    cp.apply_state(rep, view, "rtdata")
    png = cp.render_to(view, os.path.join(args.output, "cp_rtdata_%dranks.png" % cp.num_ranks()))

    # Every rank must draw its own piece with the cell-projection mapper.
    checks += 1
    obj = cp.cell_projection_object(rep)
    name = obj.GetActiveVolumeMapper().GetClassName()
    if name != "vtkCellProjectionMapper":
        failures.append("rank %d: active mapper is %s" % (cp.rank(), name))
    # ... and only its piece: after ParaView's redistribution for ordered
    # compositing, a part of the mesh's bounding box.
    checks += 1
    piece = obj.GetActiveVolumeMapper().GetInputDataObject(0, 0)
    cells = piece.GetNumberOfCells() if piece else 0
    bounds = piece.GetBounds() if cells else (0, -1, 0, -1, 0, -1)
    part = 1.0
    for axis in range(3):
        lo, hi = cp.SCENE_BOUNDS[2 * axis:2 * axis + 2]
        part *= max(0.0, min(hi, bounds[2 * axis + 1]) - max(lo, bounds[2 * axis])) / (hi - lo)
    print("rank %d of %d: %s renders %d cells in %.0f%% of the mesh's box" % (
        cp.rank(), cp.num_ranks(), name, cells, 100 * part))
    if not (cells > 0 and part < 0.99):
        failures.append("rank %d does not render a piece (%d cells, %.2f of the box)"
                        % (cp.rank(), cells, part))

    if cp.rank() == 0:
        checks += 1
        if cp.num_ranks() < 2:
            failures.append("expected at least 2 ranks, got %d" % cp.num_ranks())
        checks += 1
        cp.compare(png, os.path.join(args.baselines, "cp_rtdata.png"),
                   args.threshold, failures)
        serial = os.path.join(args.output, "cp_rtdata_1rank.png")
        checks += 1
        if os.path.isfile(serial):
            cp.compare(png, serial, args.threshold, failures)
        else:
            failures.append("no 1-rank image %s (run test_representation.py first)" % serial)
        cp.finish(failures, checks)
    else:
        if failures:
            cp.finish(failures, checks)


main()
