#!/usr/bin/env python3
"""Writes the toolbar icons of Depict's six tools into addon/depict/icons/.

The files are in Blender's tool-icon format (what `bpy.app.icons.
new_triangles_from_file` reads and `WorkSpaceTool.bl_icon` takes as a path
without ".dat"): the header b"VCO\\0", the icon's width and height and two
unused start bytes, then the triangles' corner coordinates (one byte x, one
byte y, origin bottom-left, 0-255), then their corners' RGBA colours.

    python3 tools/make_tool_icons.py [--output addon/depict/icons]

Each icon is drawn from a few shapes, so it reads at toolbar size:
  annotate   a generalized cylinder swept along its drawn spine (ch. 3);
  shading    a shaded ball with a darkening stroke across it (ch. 2);
  place      a picture placed by two points (ch. 1, two-point placement);
  deform     a grid pulled by a live constraint (texture deformation);
  glue       a brush trail with the glued pins under it;
  blend      an airbrush's soft dab fading the texture out.
"""

import argparse
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUTPUT = ROOT / "addon" / "depict" / "icons"
SIZE = 256

WHITE = (255, 255, 255, 255)
SOFT = (150, 150, 150, 255)  # surfaces under what the tool draws
ACCENT = (255, 163, 51, 255)  # Depict's orange: what the tool moves or draws
DARK = (60, 60, 60, 255)


class Icon:
    def __init__(self):
        self.triangles = []  # ((x, y), colour) * 3

    def triangle(self, a, b, c, ca, cb=None, cc=None):
        self.triangles.append(((a, ca), (b, cb or ca), (c, cc or ca)))

    def quad(self, a, b, c, d, colour):
        self.triangle(a, b, c, colour)
        self.triangle(a, c, d, colour)

    def disc(self, centre, radius, colour, rim=None, light=(0.0, 0.0), segments=40, squash=1.0):
        """A filled ellipse; colour at `light` (an offset of the centre in radii), rim at the edge."""
        x0, y0 = centre
        inner = (x0 + light[0] * radius, y0 + light[1] * radius * squash)
        ring = [(x0 + radius * math.cos(2 * math.pi * k / segments),
                 y0 + squash * radius * math.sin(2 * math.pi * k / segments)) for k in range(segments)]
        for k in range(segments):
            self.triangle(inner, ring[k], ring[(k + 1) % segments], colour, rim or colour, rim or colour)

    def ring(self, centre, radius, width, colour, segments=40, squash=1.0):
        x0, y0 = centre
        def at(r, k):
            a = 2 * math.pi * k / segments
            return (x0 + r * math.cos(a), y0 + squash * r * math.sin(a))
        for k in range(segments):
            self.quad(at(radius - width / 2, k), at(radius + width / 2, k),
                      at(radius + width / 2, k + 1), at(radius - width / 2, k + 1), colour)

    def stroke(self, points, width, colour, round_ends=True):
        """A polyline `width` wide, with round joints."""
        for (ax, ay), (bx, by) in zip(points, points[1:]):
            length = math.hypot(bx - ax, by - ay) or 1.0
            nx, ny = -(by - ay) / length * width / 2, (bx - ax) / length * width / 2
            self.quad((ax + nx, ay + ny), (ax - nx, ay - ny), (bx - nx, by - ny), (bx + nx, by + ny), colour)
        joints = points if round_ends else points[1:-1]
        for p in joints:
            self.disc(p, width / 2, colour, segments=16)

    def encode(self):
        def byte(v):
            return max(0, min(SIZE - 1, int(round(v))))
        coords = bytearray()
        colours = bytearray()
        for corners in self.triangles:
            for (x, y), colour in corners:
                coords += bytes((byte(x), byte(y)))
                colours += bytes(colour)
        return b"VCO\0" + bytes((SIZE - 1, SIZE - 1, 0, 0)) + bytes(coords) + bytes(colours)


def curve(p0, p1, p2, p3, samples=24):
    """A cubic Bézier's points."""
    out = []
    for i in range(samples + 1):
        t = i / samples
        u = 1 - t
        out.append(tuple(u**3 * a + 3 * u * u * t * b + 3 * u * t * t * c + t**3 * d
                         for a, b, c, d in zip(p0, p1, p2, p3)))
    return out


def annotate():
    icon = Icon()
    spine = curve((52, 44), (60, 150), (170, 110), (204, 212))
    # The swept surface: a tube whose radius follows the spine, then its rings.
    for (ax, ay), (bx, by) in zip(spine, spine[1:]):
        length = math.hypot(bx - ax, by - ay)
        nx, ny = -(by - ay) / length * 38, (bx - ax) / length * 38
        icon.quad((ax + nx, ay + ny), (ax - nx, ay - ny), (bx - nx, by - ny), (bx + nx, by + ny), SOFT)
    for i in (0, 12, 24):
        icon.disc(spine[i], 38, SOFT, segments=24)
    for i in (0, 12, 24):
        icon.ring(spine[i], 36, 8, WHITE, squash=0.45)
    icon.stroke(spine, 14, ACCENT)
    return icon


def shading():
    icon = Icon()
    icon.disc((128, 128), 100, WHITE, rim=DARK, light=(-0.4, 0.4), segments=48)
    icon.stroke(curve((58, 86), (100, 60), (160, 70), (200, 120)), 18, ACCENT)
    return icon


def place():
    icon = Icon()
    corners = [(58, 92), (172, 46), (206, 160), (92, 206)]
    icon.quad(*corners, SOFT)
    for a, b in zip(corners, corners[1:] + corners[:1]):
        icon.stroke([a, b], 12, WHITE)
    first, second = (96, 100), (164, 148)
    icon.stroke([first, second], 8, ACCENT, round_ends=False)
    for p in (first, second):
        icon.disc(p, 20, ACCENT)
        icon.disc(p, 9, DARK)
    return icon


def deform():
    icon = Icon()
    pull = (150, 150)

    def warp(x, y):
        d = math.hypot(x - 128, y - 128)
        w = math.exp(-(d / 70.0) ** 2)
        return (x + 26 * w, y + 26 * w)

    lines = [40 + 44 * k for k in range(5)]
    for c in lines:
        icon.stroke([warp(c, 40 + 11 * i) for i in range(17)], 9, WHITE)
        icon.stroke([warp(40 + 11 * i, c) for i in range(17)], 9, WHITE)
    icon.stroke([(128, 128), pull], 10, ACCENT)
    icon.disc(pull, 22, ACCENT)
    icon.disc(pull, 10, DARK)
    return icon


def glue():
    icon = Icon()
    trail = curve((44, 70), (90, 200), (160, 40), (212, 170))
    icon.stroke(trail, 52, SOFT)
    icon.stroke(trail, 8, WHITE)
    for i in (4, 12, 20):
        icon.disc(trail[i], 17, ACCENT)
        icon.disc(trail[i], 7, DARK)
    return icon


def blend():
    icon = Icon()
    icon.disc((118, 112), 92, (255, 255, 255, 230), rim=(255, 255, 255, 0), segments=48)
    icon.disc((118, 112), 30, ACCENT, rim=(255, 163, 51, 0), segments=32)
    nozzle = [(176, 170), (214, 208), (226, 196), (188, 158)]
    icon.quad(*nozzle, WHITE)
    return icon


ICONS = {
    "depict.annotate": annotate,
    "depict.shading": shading,
    "depict.texture_place": place,
    "depict.texture_deform": deform,
    "depict.texture_glue": glue,
    "depict.texture_blend": blend,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--output", type=Path, default=OUTPUT)
    args = parser.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)
    for name, draw in ICONS.items():
        (args.output / f"{name}.dat").write_bytes(draw().encode())
        print(args.output / f"{name}.dat")


if __name__ == "__main__":
    main()
