#!/usr/bin/env python3
"""Reads `jointsynth export` output with VTK's own readers, as ParaView does (python3-vtk9).

usage: vtk_read_export.py VTP_DIR PLY_DIR

Checks fixed.vtp (the fixed body, once) and every moving_NNNN.vtp: the reader finds points and
triangles; no two points share a position; no triangle has zero area; the .vtp has the point array
`contact` (0/1); the .ply's vertex colours come through as the point array `RGB`, red (230, 38, 26)
exactly where the moving .vtp's contact is 1, and, for the fixed body, exactly on the points of
fixed_contact_NNNN.vtp (its patch at that step). Prints one line per problem and exits 1 if there is
any.
"""
import glob
import os
import sys

from vtkmodules.vtkIOPLY import vtkPLYReader
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
import numpy as np

problems = []


def problem(text):
    problems.append(text)
    print("FAIL " + text)


def read(reader_class, path):
    reader = reader_class()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def check_mesh(poly, path):
    points = vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float64)
    if poly.GetNumberOfPoints() == 0 or poly.GetNumberOfPolys() == 0:
        problem(f"{path}: no points or no triangles")
        return points, None
    unique = np.unique(points, axis=0)
    if len(unique) != len(points):
        problem(f"{path}: {len(points)} points for {len(unique)} positions")
    cells = vtk_to_numpy(poly.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    a, b, c = points[cells[:, 0]], points[cells[:, 1]], points[cells[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    if np.any(area <= 0):
        problem(f"{path}: {int(np.sum(area <= 0))} of {len(area)} triangles have zero area")
    return points, cells


vtp_dir, ply_dir = sys.argv[1], sys.argv[2]
vtps = sorted(glob.glob(os.path.join(vtp_dir, "moving_*.vtp")))
if not vtps:
    problem(f"{vtp_dir}: no moving_*.vtp files")
fixed_path = os.path.join(vtp_dir, "fixed.vtp")
fixed_points, _ = check_mesh(read(vtkXMLPolyDataReader, fixed_path), fixed_path)
red_rgb = [230, 38, 26]
marked_total = 0
for vtp in vtps:
    stem = os.path.splitext(os.path.basename(vtp))[0]
    frame = stem.split("_")[1]
    poly = read(vtkXMLPolyDataReader, vtp)
    points, _ = check_mesh(poly, vtp)
    contact_array = poly.GetPointData().GetArray("contact")
    if contact_array is None:
        problem(f"{vtp}: no point array 'contact'")
        continue
    contact = vtk_to_numpy(contact_array)
    if not set(np.unique(contact)).issubset({0.0, 1.0}):
        problem(f"{vtp}: contact values other than 0 and 1")
    for body, body_points, expected in (("moving", points, None), ("fixed", fixed_points, frame)):
        ply_path = os.path.join(ply_dir, f"{body}_{frame}.ply")
        ply = read(vtkPLYReader, ply_path)
        ply_points, _ = check_mesh(ply, ply_path)
        rgb_array = ply.GetPointData().GetArray("RGB")
        if rgb_array is None:
            problem(f"{ply_path}: VTK's reader finds no 'RGB' point array")
            continue
        if len(ply_points) != len(body_points) or not np.allclose(ply_points, body_points, atol=1e-4):
            problem(f"{ply_path}: points differ from the {body} .vtp")
            continue
        red = np.all(vtk_to_numpy(rgb_array) == red_rgb, axis=1)
        marked_total += int(red.sum())
        if expected is None:
            if not np.array_equal(red, contact == 1.0):
                problem(f"{ply_path}: red vertices {int(red.sum())}, contact vertices {int((contact == 1).sum())}")
            continue
        patch_path = os.path.join(vtp_dir, f"fixed_contact_{frame}.vtp")
        patch = read(vtkXMLPolyDataReader, patch_path)
        patch_points = set()
        if patch.GetNumberOfPoints() > 0:
            patch_points = {tuple(p) for p in vtk_to_numpy(patch.GetPoints().GetData()).astype(np.float64)}
        if {tuple(p) for p in ply_points[red].astype(np.float64)} != patch_points:
            problem(f"{ply_path}: red vertices {int(red.sum())}, {patch_path}: {len(patch_points)} points")
print(f"{len(vtps) + 1} surfaces read by VTK; {marked_total} contact vertices in red")
sys.exit(1 if problems else 0)
