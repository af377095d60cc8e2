"""Read Object File Format (.off) triangle meshes into the native core's arrays.

Pure NumPy, no bpy: plain pytest tests it (tests/addon/test_off_format.py).
Handles the common subset: an "OFF" header, "#" comments, counts, vertex
rows, then polygon rows "k i0 ... i(k-1)" (all of them triangles).
"""

import numpy as np


def read_off(path):
    """Return (V float64 (n, 3), F int32 (m, 3)) from an OFF file of triangles."""
    lines = []
    with open(path, encoding="ascii") as file:
        for line in file:
            line = line.split("#", 1)[0].strip()
            if line:
                lines.append(line)
    if not lines or not lines[0].startswith("OFF"):
        raise ValueError(f"{path}: not an OFF file (no OFF header)")
    header = lines[0][3:].split() or lines.pop(1).split()
    vertex_count, face_count = int(header[0]), int(header[1])
    body = lines[1:]
    if len(body) < vertex_count + face_count:
        raise ValueError(f"{path}: expected {vertex_count} vertices and {face_count} faces")
    V = np.array([row.split()[:3] for row in body[:vertex_count]], dtype=np.float64)
    faces = [row.split() for row in body[vertex_count:vertex_count + face_count]]
    if any(row[0] != "3" or len(row) < 4 for row in faces):
        raise ValueError(f"{path}: only triangle faces are supported")
    F = np.array([row[1:4] for row in faces], dtype=np.int32)
    return np.ascontiguousarray(V.reshape(-1, 3)), np.ascontiguousarray(F.reshape(-1, 3))
