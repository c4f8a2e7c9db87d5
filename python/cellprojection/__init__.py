# SPDX-License-Identifier: BSD-3-Clause
"""CellProjection: cell-projection volume rendering of tetrahedral meshes for VTK.

    from cellprojection.vtkCellProjectionMapper import vtkCellProjectionMapper
    from cellprojection import pyvista as cpv            # add_volume for PyVista
    cellproj-render mesh.vtu -o out.png                  # the CLI

The compiled module is tied to the VTK it was built against: loading it into
another VTK would crash or misbehave, so importing the package checks first.
"""
from ._build_info import VERSION as __version__, VTK_VERSION as built_for_vtk


def _check_vtk():
    try:
        from vtkmodules.vtkCommonCore import vtkVersion
    except ImportError as exc:
        raise ImportError(
            f"cellprojection {__version__} needs VTK {built_for_vtk}'s Python modules "
            f"(vtkmodules), which cannot be imported ({exc}). Install python3-vtk9 or the "
            f"VTK this package was built for.") from exc
    found = vtkVersion.GetVTKVersion()
    if found.split(".")[:2] != built_for_vtk.split(".")[:2]:
        import vtkmodules
        raise ImportError(
            f"cellprojection {__version__} was built for VTK {built_for_vtk}, but the VTK "
            f"imported is {found} (from {vtkmodules.__path__[0]}). Rebuild the package "
            f"against this VTK (pip install --force-reinstall . from its sources) or use "
            f"the VTK it was built for.")
    return found


vtk_version = _check_vtk()

