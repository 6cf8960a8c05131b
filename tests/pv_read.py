"""Run by pvpython (tests/test_exports.py): read an XDMF sidecar and a .pvd with ParaView's own
readers and print one JSON line with what they saw at one frame."""
import json
import sys

from paraview import servermanager as sm
from paraview.simple import PVDReader, XDMFReader
from vtk.numpy_interface import dataset_adapter as dsa

xdmf, pvd, frame = sys.argv[1], sys.argv[2], int(sys.argv[3])
out = {}
for key, reader in (("xdmf", XDMFReader(FileNames=[xdmf])), ("pvd", PVDReader(FileName=pvd))):
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    reader.UpdatePipeline(times[frame])
    data = sm.Fetch(reader)
    while data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    w = dsa.WrapDataObject(data)
    out[key] = {"times": times, "n_points": data.GetNumberOfPoints(), "n_cells": data.GetNumberOfCells(),
                "points": w.Points.tolist(), "velocity": w.PointData["velocity"].tolist(),
                "radius": w.PointData["radius"].tolist(), "stripe": w.PointData["stripe"].tolist()}
print(json.dumps(out))
