# SPDX-License-Identifier: BSD-3-Clause
"""The plugin adds "Cell Projection Volume" for unstructured grids, the
representation draws with vtkCellProjectionMapper, forwards the mapper
properties, and its image matches the Bunyk ray-cast baseline (1 rank)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cpv_common as cp  # noqa: E402


def main():
    args, view, rep = cp.start(globals(), "Surface")
    failures = []
    checks = 0

    checks += 1
    available = list(rep.GetProperty("Representation").Available)
    if cp.REP_TYPE not in available:
        failures.append("%r not offered; got %s" % (cp.REP_TYPE, available))
    rep.Representation = cp.REP_TYPE
    cp.apply_state(rep, view, "rtdata")
    test_png = cp.render_to(view, os.path.join(args.output, "cp_rtdata_1rank.png"))

    # ParaView falls back to projected tetrahedra for an unknown mapper name,
    # so check the mapper that is really used.
    checks += 1
    obj = cp.cell_projection_object(rep)
    mapper = obj.GetActiveVolumeMapper()
    name = mapper.GetClassName() if mapper else None
    print("representation %s, active mapper %s" % (obj.GetClassName(), name))
    if name != "vtkCellProjectionMapper" or obj.GetActor().GetMapper() is not mapper:
        failures.append("active mapper is %s, not vtkCellProjectionMapper" % name)

    # Colour map, opacity function, unit distance and array are the ones set
    # on the (shared) Volume representation properties.
    checks += 1
    prop = obj.GetActor().GetProperty()
    shared = [prop.GetRGBTransferFunction(0) is rep.LookupTable.GetClientSideObject(),
              prop.GetScalarOpacity(0) is rep.ScalarOpacityFunction.GetClientSideObject(),
              prop.GetScalarOpacityUnitDistance() == cp.UNIT_DISTANCE,
              mapper.GetArrayName() == "RTData"]
    if not all(shared):
        failures.append("LookupTable/ScalarOpacityFunction/unit distance/array "
                        "not shared: %s" % shared)

    # The stock "Select Mapper" property must not switch the mapper away.
    checks += 1
    rep.SelectMapper = "Projected tetra"
    cp.render_to(view, os.path.join(args.output, "cp_selectmapper.png"))
    if obj.GetActiveVolumeMapper().GetClassName() != "vtkCellProjectionMapper":
        failures.append("SelectMapper switched the mapper away")

    # Mapper properties reach the VTK object (read back through the
    # information-only properties, i.e. via the ClientServer wrapping).
    checks += 1
    rep.Backend = "Serial"
    rep.Integration = "Sampled"
    rep.NumberOfSamples = 5
    rep.NumberOfThreads = 1
    rep.NumberOfHashBlocks = "16"
    rep.MemoryBudget = 256
    rep.ProgressiveRendering = 0
    got = cp.mapper_settings(rep)
    if got != [1, 1, 5, 1, 16, 256, 0]:
        failures.append("mapper settings not forwarded: %s" % got)
    rep.Backend = "Auto"
    rep.Integration = "Exact"
    rep.NumberOfThreads = 0
    rep.NumberOfHashBlocks = "Auto"
    rep.MemoryBudget = 0
    rep.ProgressiveRendering = 1

    checks += 1
    cp.compare(test_png, os.path.join(args.baselines, "cp_rtdata.png"),
               args.threshold, failures)
    cp.finish(failures, checks)


main()
