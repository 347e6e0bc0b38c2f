#!/usr/bin/python3
"""Writes tests/data/vtk_xml/: the known particles of the particle reader tests, written by VTK's
own XML writers (vtkXMLUnstructuredGridWriter, vtkXMLPolyDataWriter) in each data mode,
compressor, header type and byte order, so that the tests read what VTK (and ParaView, which
uses these writers) really writes. Needs VTK's Python module (Debian: python3-vtk9; it is not
in scripts/install-deps.sh, as only this script needs it):
    /usr/bin/python3 scripts/make_vtk_xml_samples.py
Each file holds `copies` copies of the 4 known particles, copy k moved by 200 k along x
(tests/particle_formats_xml_npy_test.cpp, VtkWrittenFilesRead); 300 copies make arrays of
several 1024-byte compression blocks."""
import os

import vtk

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data", "vtk_xml")
POS = [(0.5, -1.25, 2), (1e-3, 3.5, -7), (-2.75, 0, 0.125), (100.5, -0.0625, 9)]
RAD = [0.5, 0.25, 1.5, 2]
STR = [1, -0.5, 2.25, 0.75]
VEL = [(1, 2, 3), (-1, 0.5, 0), (0, 0, -9.75), (4, -4, 0.25)]


def dataset(kind, copies):
    points = vtk.vtkPoints()
    points.SetDataTypeToFloat()
    radius, strength, velocity, density = vtk.vtkFloatArray(), vtk.vtkDoubleArray(), vtk.vtkFloatArray(), vtk.vtkFloatArray()
    radius.SetName("radius")
    strength.SetName("strength")
    velocity.SetName("velocity")
    velocity.SetNumberOfComponents(3)
    density.SetName("density")  # not read
    for k in range(copies):
        for i, p in enumerate(POS):
            points.InsertNextPoint(p[0] + 200 * k, p[1], p[2])
            radius.InsertNextValue(RAD[i])
            strength.InsertNextValue(STR[i])
            velocity.InsertNextTuple3(*VEL[i])
            density.InsertNextValue(1000)
    data = vtk.vtkUnstructuredGrid() if kind == "vtu" else vtk.vtkPolyData()
    data.SetPoints(points)
    cells = vtk.vtkCellArray()
    for i in range(points.GetNumberOfPoints()):
        cells.InsertNextCell(1)
        cells.InsertCellPoint(i)
    if kind == "vtu":
        data.SetCells(vtk.VTK_VERTEX, cells)
    else:
        data.SetVerts(cells)
    for a in (density, radius, strength, velocity):
        data.GetPointData().AddArray(a)
    return data


def write(name, mode, compressor="none", header="UInt32", encode=True, copies=1, big=False):
    kind = name.rsplit(".", 1)[1]
    w = vtk.vtkXMLUnstructuredGridWriter() if kind == "vtu" else vtk.vtkXMLPolyDataWriter()
    w.SetFileName(os.path.join(OUT, name))
    w.SetInputData(dataset(kind, copies))
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
    {"none": w.SetCompressorTypeToNone, "zlib": w.SetCompressorTypeToZLib, "lz4": w.SetCompressorTypeToLZ4}[compressor]()
    w.SetHeaderTypeToUInt64() if header == "UInt64" else w.SetHeaderTypeToUInt32()
    w.SetEncodeAppendedData(encode)
    w.SetBlockSize(1024)
    if big:
        w.SetByteOrderToBigEndian()
    w.Write()


os.makedirs(OUT, exist_ok=True)
write("ascii_1.vtu", "ascii")
write("binary_none_uint32_1.vtu", "binary")
write("binary_none_uint64_1.vtp", "binary", header="UInt64")
write("binary_zlib_uint32_300.vtu", "binary", "zlib", copies=300)
write("binary_lz4_uint64_300.vtp", "binary", "lz4", "UInt64", copies=300)
write("appended_raw_none_uint32_1.vtu", "appended", encode=False)
write("appended_raw_zlib_uint64_300.vtu", "appended", "zlib", "UInt64", encode=False, copies=300)
write("appended_raw_lz4_uint32_300.vtp", "appended", "lz4", encode=False, copies=300)
write("appended_base64_none_uint64_1.vtp", "appended", header="UInt64")
write("appended_base64_zlib_uint32_300.vtu", "appended", "zlib", copies=300)
write("binary_none_bigendian_1.vtp", "binary", big=True)
write("appended_raw_zlib_bigendian_300.vtp", "appended", "zlib", encode=False, copies=300, big=True)
print("VTK", vtk.vtkVersion.GetVTKVersion(), "wrote", len(os.listdir(OUT)), "files to", os.path.normpath(OUT))
