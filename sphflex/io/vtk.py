"""VTK PolyData (``.vtp``) particle files and ``.pvd`` collections for ParaView.

Written with VTK's own XML writer (binary, appended, optionally compressed), each file atomically.
"""
from __future__ import annotations

import os
from xml.sax.saxutils import quoteattr

import numpy as np

from .atomic import atomic_path, write_text


#: ``--compress`` choices for the VTK files: zlib (level 1) beside HDF5's gzip, LZ4 (nearly free)
#: beside HDF5's lzf; ParaView (5.5 and later) reads both as it reads uncompressed files
COMPRESSORS = {"none": None, "gzip": "ZLib", "lzf": "LZ4"}


def write_vtp(path: str, pos, fields: dict, compress="none"):
    """Write points ``pos`` (N, 3) with per-point ``fields`` (name -> (N,) or (N, 3) array);
    ``compress``: a key of :data:`COMPRESSORS`."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    # the VTK arrays point at the numpy arrays (deep=False: VTK keeps a reference to each), so
    # the file's fields are held once, not twice, while it is written
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    n = len(pos)
    poly = vtkPolyData()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(pos, deep=False))
    poly.SetPoints(pts)
    # one vertex cell per point so that ParaView draws them without a filter
    conn = np.arange(n, dtype=np.int64)
    offs = np.arange(n + 1, dtype=np.int64)
    verts = vtkCellArray()
    verts.SetData(numpy_to_vtk(offs, deep=False), numpy_to_vtk(conn, deep=False))
    poly.SetVerts(verts)
    pd = poly.GetPointData()
    for name, arr in fields.items():
        a = np.ascontiguousarray(arr)
        if a.dtype == np.int8:
            a = a.astype(np.int32)
        v = numpy_to_vtk(a, deep=False)
        v.SetName(name)
        pd.AddArray(v)
    with atomic_path(path) as tmp:
        w = vtkXMLPolyDataWriter()
        w.SetFileName(tmp)
        w.SetInputData(poly)
        w.SetDataModeToAppended()
        w.EncodeAppendedDataOff()
        kind = COMPRESSORS[compress or "none"]
        if kind is None:
            w.SetCompressorTypeToNone()
        elif kind == "LZ4":
            w.SetCompressorTypeToLZ4()
        else:
            w.SetCompressorTypeToZLib()
            w.SetCompressionLevel(1)    # level 5 is 1 % smaller and 50 % slower (docs/file-formats.md)
        if not w.Write():
            raise _vtk_error(w.GetErrorCode(), path)


def _vtk_error(code, path):
    """The error of a failed VTK write: VTK reports an error code, not an exception."""
    import errno

    from vtkmodules.vtkCommonMisc import vtkErrorCode

    from ..errors import OutputError

    if code == vtkErrorCode.OutOfDiskSpaceError:
        return OutputError(f"no space left on device writing {path}")
    if code == vtkErrorCode.CannotOpenFileError:
        return OutputError(f"cannot write to {path}: {os.strerror(errno.EACCES)}")
    return OSError(f"VTK could not write {path} ({vtkErrorCode.GetStringFromErrorCode(code)})")


def write_pvd(path: str, entries):
    """``entries``: (time, relative file name) pairs."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">', "  <Collection>"]
    for t, name in entries:
        lines.append(f'    <DataSet timestep="{t:.9g}" part="0" file={quoteattr(name)}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    write_text(path, "\n".join(lines))


def read_vtp(path: str):
    """Points and point arrays of a ``.vtp`` file (for tests and post-processing)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    if not os.path.exists(path):
        raise FileNotFoundError(path)
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    out = r.GetOutput()
    pos = vtk_to_numpy(out.GetPoints().GetData())
    pd = out.GetPointData()
    fields = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    return pos, fields
