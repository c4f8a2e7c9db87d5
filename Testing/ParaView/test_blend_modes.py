# SPDX-License-Identifier: BSD-3-Clause
"""BlendMode and IsosurfaceValues, named as on ParaView's image volume
representation, reach vtkCellProjectionMapper: each mode gives its own
picture, and the isosurfaces match ParaView's own Volume representation of
the same field resampled to image data (its GPU ray caster with Isosurface
blending, the one mode both offer in every ParaView this supports)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cpv_common as cp  # noqa: E402

ISOVALUES = [120.0, 200.0]
MODES = ["Composite", "Maximum Intensity", "Minimum Intensity", "Average Intensity",
         "Additive", "Isosurface"]


def main():
    args, view, rep = cp.start(globals())
    failures = []
    checks = 0
    cp.apply_state(rep, view, "rtdata")
    rep.IsosurfaceValues = ISOVALUES
    pngs = {}
    for value, mode in enumerate(MODES):
        rep.BlendMode = mode
        pngs[mode] = cp.render_to(
            view, os.path.join(args.output, "cp_blend_%s.png" % mode.replace(" ", "_")))
        checks += 1
        rep.SMProxy.UpdatePropertyInformation()
        got = rep.SMProxy.GetProperty("BlendModeInfo").GetElement(0)
        if got != value:
            failures.append("BlendMode %s reached the mapper as %s" % (mode, got))
        if mode != "Composite":
            checks += 1
            err, _ = cp.image_error(pngs[mode], pngs["Composite"])
            print("%s vs composite: image error %.1f" % (mode, err))
            if err <= 10 * args.threshold:
                failures.append("%s looks like composite (error %.4f)" % (mode, err))

    # ParaView's own volume representation of the resampled field, with the
    # same colour map, opacity, unit distance and isovalues.
    volume = cp.show_resampled_volume(rep, view, "Isosurface")
    volume.IsosurfaceValues = ISOVALUES
    theirs = cp.render_to(view, os.path.join(args.output, "pv_volume_isosurface.png"))
    # The two differ on rays that graze a surface and at the silhouette
    # (the image fills its bounding box): measured 0.004 at this threshold.
    checks += 1
    cp.compare(pngs["Isosurface"], theirs, args.threshold, failures)
    cp.finish(failures, checks)


main()
