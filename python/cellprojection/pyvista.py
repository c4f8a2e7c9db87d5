# SPDX-License-Identifier: BSD-3-Clause
"""vtkCellProjectionMapper for PyVista users, in PyVista's own vocabulary.

    import pyvista as pv
    from cellprojection import pyvista as cpv

    pl = pv.Plotter()
    cpv.add_volume(pl, mesh, scalars="T1", cmap="viridis", opacity="sigmoid")
    pl.show()

``add_volume(plotter, mesh, ...)`` takes what ``Plotter.add_volume`` takes for
an ``UnstructuredGrid`` and does what it does: PyVista itself reads the
arguments (colour map names and LookupTables, the named opacity transfer
functions such as "linear" and "sigmoid" or an array, ``clim``, point or
cell data, ``opacity_unit_distance``, the scalar bar and its arguments, grids
that are not all tetrahedra, which it tetrahedralizes), builds the volume
property and adds the actor; then the volume's mapper, a
vtkUnstructuredGridVolumeRayCastMapper, is replaced with this renderer's,
reading the same grid and scalars. So the picture is PyVista's, rendered by
cell projection: exact, without the ray-cast mapper's cracks, and with the
backends below. Returns the actor, as ``Plotter.add_volume`` does.
"""

BACKENDS = ("auto", "serial", "openmp", "cuda")


def add_volume(plotter, mesh, scalars=None, cmap=None, opacity="linear", clim=None,
               opacity_unit_distance=None, show_scalar_bar=None, backend="auto", **kwargs):
    """Add ``mesh`` to ``plotter`` as a volume rendered by vtkCellProjectionMapper.

    Arguments are those of ``pyvista.Plotter.add_volume``, and ``backend``:
    "auto" (CUDA when a device is present, else OpenMP), "serial", "openmp"
    or "cuda". ``mapper`` cannot be chosen: this renderer is the mapper.
    """
    import pyvista

    from .vtkCellProjectionMapper import vtkCellProjectionMapper

    if "mapper" in kwargs:
        raise TypeError("add_volume() got 'mapper': cellprojection.pyvista renders with "
                        "vtkCellProjectionMapper; use pyvista.Plotter.add_volume for others")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    grid = pyvista.wrap(mesh)
    if grid is None:
        raise TypeError(f"cannot volume render {type(mesh).__name__}")
    if not isinstance(grid, pyvista.UnstructuredGrid):
        # ImageData, RectilinearGrid, StructuredGrid...: PyVista would draw
        # those with an image mapper; as cells, they are this mapper's.
        grid = grid.cast_to_unstructured_grid()
    actor = plotter.add_volume(grid, scalars=scalars, cmap=cmap, opacity=opacity, clim=clim,
                               opacity_unit_distance=opacity_unit_distance,
                               show_scalar_bar=show_scalar_bar, mapper="ugrid", **kwargs)
    replaced = actor.GetMapper()
    ours = vtkCellProjectionMapper()
    ours.SetInputData(replaced.GetInput())
    ours.SetScalarMode(replaced.GetScalarMode())
    ours.SetArrayAccessMode(replaced.GetArrayAccessMode())
    if replaced.GetArrayName():
        ours.SelectScalarArray(replaced.GetArrayName())
    ours.SetBlendMode(replaced.GetBlendMode())
    ours.SetBackend(BACKENDS.index(backend))
    actor.SetMapper(ours)
    return actor
