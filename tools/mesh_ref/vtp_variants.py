"""Write talus.vtp (opensim-models Geometry, ASCII) in VTK's binary layouts.

Run from the repository root with a Python that has the `vtk` package:
    python tools/mesh_ref/vtp_variants.py
Outputs go to crates/sinew-io/tests/data/mesh/ (reference files for the
mesh reader's tests: the same mesh as the ASCII original).
"""
import os
import vtk

d = os.path.join("crates", "sinew-io", "tests", "data", "mesh")
r = vtk.vtkXMLPolyDataReader()
r.SetFileName(os.path.join(d, "talus.vtp"))
r.Update()
print("VTK", vtk.vtkVersion.GetVTKVersion(), r.GetOutput().GetNumberOfPoints(), "points")

def write(name, mode, compress, encode=True, header64=False):
    w = vtk.vtkXMLPolyDataWriter()
    w.SetInputData(r.GetOutput())
    w.SetFileName(os.path.join(d, name))
    {"binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
    w.SetEncodeAppendedData(encode)
    if compress:
        w.SetCompressorTypeToZLib()
    else:
        w.SetCompressorTypeToNone()
    if header64:
        w.SetHeaderTypeToUInt64()
    assert w.Write() == 1, name

write("talus_binary_zlib.vtp", "binary", True)
write("talus_binary.vtp", "binary", False)
write("talus_appended_raw.vtp", "appended", False, encode=False)
write("talus_appended_base64_zlib.vtp", "appended", True, encode=True)
write("talus_binary_uint64_zlib.vtp", "binary", True, header64=True)
