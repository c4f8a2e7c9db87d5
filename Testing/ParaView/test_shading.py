# SPDX-License-Identifier: BSD-3-Clause
"""Shade, Ambient, Diffuse, Specular and SpecularPower, named as on ParaView's
image volume representation, reach the volume property vtkCellProjectionMapper
renders with (read back through ShadeInfo...SpecularPowerInfo) and light the
picture: shaded composite and isosurface images differ from unshaded ones,
each of the four settings changes the shaded one, and the shaded composite
matches ParaView's own Volume representation of the same field resampled to
image data (vtkSmartVolumeMapper, i.e. the GPU ray caster, with the same
settings), under one headlight and under ParaView's default light kit."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cpv_common as cp  # noqa: E402
from paraview.simple import AddLight  # noqa: E402

# As Testing/Python/TestCellProjectionBlendModes.py's headlight case.
LIGHTING = {"Ambient": 0.2, "Diffuse": 0.7, "Specular": 0.3, "SpecularPower": 15.0}
# Under ParaView's default light kit only diffuse is compared (see lights()).
KIT_LIGHTING = {"Ambient": 0.0, "Specular": 0.0}
ISOVALUES = [120.0, 200.0]
# Shaded against unshaded: at least this mean difference (levels). Measured
# 17.2 (composite) and 6.9 (isosurface, mostly dark background).
MIN_SHADE_CHANGE = 3.0
# One setting changed (Ambient 0.6, Diffuse 0.3, Specular 0, SpecularPower
# 5 instead of LIGHTING's): at least this. Measured 17.1, 8.9, 1.4, 2.1; a
# second render of the same settings differs by exactly 0, which is what a
# setting lost on the way would give.
MIN_SETTING_CHANGE = 0.5
# Shaded composite against ParaView's Volume on the resampled field: mean
# difference (levels, over RGB) and fraction of pixels more than 10 levels
# apart. Ours with ShadingGradient Cell, each tetrahedron's constant
# gradient, which the GPU mapper's central differences on the image (five
# times finer than the tetrahedra) follow. Measured on Debian 12 (ParaView
# 5.11, Mesa llvmpipe): headlight 1.16 and 0.005, light kit diffuse 0.95
# and 0 (unshaded the two differ by 1.36 and 0: the GPU mapper's sampling
# and silhouette); with our default smooth normals it is 3.4 and 0.16. The
# limits leave room for other Mesa versions and fail the smooth normals.
MAX_MEAN = 2.5
MAX_FAR = 0.05


def difference(a_png, b_png, far=10):
    """Mean absolute difference (levels, over the RGB channels) and the
    fraction of pixels where a channel differs by more than `far` levels
    (as the VTK Python test measures it; pvbatch's Python has no numpy)."""
    from vtkmodules.vtkIOImage import vtkPNGReader
    arrays = []
    for path in (a_png, b_png):
        reader = vtkPNGReader()
        reader.SetFileName(path)
        reader.Update()
        arrays.append(reader.GetOutput().GetPointData().GetScalars())
    sa, sb = arrays
    n = sa.GetNumberOfTuples()
    total, off = 0.0, 0
    for i in range(n):
        d = [abs(x - y) for x, y in zip(sa.GetTuple3(i), sb.GetTuple3(i))]
        total += sum(d)
        off += max(d) > far
    return total / (3 * n), off / n


def add_headlight(view):
    """A headlight, off until lights() switches to it (set by XML name: the
    Python names are labels)."""
    light = AddLight(view=view)
    light.SetPropertyWithName("LightType", 1)  # Headlight
    light.SetPropertyWithName("LightSwitch", 0)
    return light


def lights(view, headlight, kit):
    """ParaView's default lights (a light kit) or the headlight alone. With
    more than one light vtkGPUVolumeRayCastMapper adds the lights' ambient
    colours instead of the volume's colour x ambient and keeps the last
    light's specular only, so under the kit it is compared diffuse only;
    under one headlight the two models are the same."""
    view.UseLight = 1 if kit else 0
    headlight.SetPropertyWithName("LightSwitch", 0 if kit else 1)


def shading_info(rep):
    proxy = rep.SMProxy
    proxy.UpdatePropertyInformation()
    return [proxy.GetProperty(name + "Info").GetElement(0) for name in
            ("Shade", "Ambient", "Diffuse", "Specular", "SpecularPower")]


def set_lighting(rep, shade, **overrides):
    rep.Shade = shade
    for name, value in dict(LIGHTING, **overrides).items():
        setattr(rep, name, value)


def main():
    args, view, rep = cp.start(globals())
    failures = []
    checks = 0
    headlight = add_headlight(view)
    lights(view, headlight, kit=False)
    cp.apply_state(rep, view, "rtdata")
    rep.IsosurfaceValues = ISOVALUES
    out = lambda name: os.path.join(args.output, name + ".png")  # noqa: E731

    # The Cell Projection group shows Shade (Ambient...SpecularPower are the
    # surface's, in its Lighting group).
    checks += 1
    proxy = rep.SMProxy
    groups = [proxy.GetPropertyGroup(i) for i in range(proxy.GetNumberOfPropertyGroups())]
    group = next((g for g in groups if g.GetXMLLabel() == "Cell Projection"), None)
    names = ([group.GetPropertyName(j) for j in range(group.GetNumberOfProperties())]
             if group else [])
    if "Shade" not in names:
        failures.append("Shade is not in the Cell Projection group: %s" % names)

    pngs = {}
    want = [1] + [LIGHTING[n] for n in ("Ambient", "Diffuse", "Specular", "SpecularPower")]
    for mode in ("Composite", "Isosurface"):
        rep.BlendMode = mode
        key = mode.lower()
        set_lighting(rep, 0)
        pngs[key + "_flat"] = cp.render_to(view, out("cp_shade_%s_off" % key))
        checks += 1
        if shading_info(rep)[0] != 0:
            failures.append("%s: Shade 0 reached the mapper as %s" % (mode, shading_info(rep)))
        set_lighting(rep, 1)
        pngs[key] = cp.render_to(view, out("cp_shade_%s_on" % key))
        checks += 1
        got = shading_info(rep)
        if got != want:
            failures.append("%s: the mapper's property has %s, not %s" % (mode, got, want))
        checks += 1
        change = difference(pngs[key], pngs[key + "_flat"])[0]
        print("%s shaded vs unshaded: mean %.2f levels (at least %.1f)"
              % (mode, change, MIN_SHADE_CHANGE))
        if change < MIN_SHADE_CHANGE:
            failures.append("%s: shading changes the image by %.2f levels only" % (mode, change))

    # The default smooth normals against each tetrahedron's own: a
    # different picture, and the setting reaches the mapper.
    rep.BlendMode = "Composite"
    set_lighting(rep, 1)
    rep.ShadingGradient = "Cell"
    pngs["composite_cell"] = cp.render_to(view, out("cp_shade_composite_cell"))
    rep.SMProxy.UpdatePropertyInformation()
    checks += 1
    if rep.SMProxy.GetProperty("ShadingGradientInfo").GetElement(0) != 1:
        failures.append("ShadingGradient Cell did not reach the mapper")
    checks += 1
    change = difference(pngs["composite_cell"], pngs["composite"])[0]
    print("cell gradients vs smooth: mean %.2f levels (at least %.1f)"
          % (change, MIN_SETTING_CHANGE))
    if change < MIN_SETTING_CHANGE:
        failures.append("ShadingGradient changes the image by %.2f levels only" % change)
    rep.ShadingGradient = "Smooth"

    # Each lighting setting changes the shaded composite.
    for name, value in (("Ambient", 0.6), ("Diffuse", 0.3), ("Specular", 0.0),
                        ("SpecularPower", 5.0)):
        set_lighting(rep, 1, **{name: value})
        png = cp.render_to(view, out("cp_shade_composite_%s" % name.lower()))
        checks += 1
        change = difference(png, pngs["composite"])[0]
        print("%s %g instead of %g: mean %.2f levels (at least %.1f)"
              % (name, value, LIGHTING[name], change, MIN_SETTING_CHANGE))
        if change < MIN_SETTING_CHANGE:
            failures.append("%s %g changes the image by %.2f levels only" % (name, value, change))
    # Against the Volume representation, with cell gradients: the GPU
    # mapper's central differences on the fine image are each tetrahedron's
    # own gradient (see MAX_MEAN).
    rep.ShadingGradient = "Cell"
    lights(view, headlight, kit=True)
    set_lighting(rep, 1, **KIT_LIGHTING)
    pngs["kit"] = cp.render_to(view, out("cp_shade_composite_kit"))

    # ParaView's own Volume representation of the resampled field, with the
    # same colour map, opacity, unit distance, lights and lighting.
    volume = cp.show_resampled_volume(rep, view, "Composite")
    for kit, key in ((True, "kit"), (False, "composite")):
        lights(view, headlight, kit)
        set_lighting(volume, 1, **(KIT_LIGHTING if kit else {}))
        theirs = cp.render_to(view, out("pv_volume_shaded_%s" % key))
        checks += 1
        mean, far = difference(pngs[key + "_cell" if key == "composite" else key], theirs)
        print("shaded composite (%s) vs ParaView's Volume: mean %.2f levels (allowed %.1f), "
              "%.4f of the pixels > 10 levels apart (allowed %.2f)"
              % ("light kit, diffuse" if kit else "headlight", mean, MAX_MEAN, far, MAX_FAR))
        if mean > MAX_MEAN or far > MAX_FAR:
            failures.append("shaded composite (%s) differs from ParaView's Volume: mean %.2f, "
                            "far %.4f" % (key, mean, far))
    cp.finish(failures, checks)


main()
