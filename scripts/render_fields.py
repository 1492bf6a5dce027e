#!/usr/bin/env python3
"""Render belief-field PLYs written by `afford evaluate --fields` into one PNG.

    scripts/render_fields.py OUT.png FIELD.ply [FIELD.ply ...]

Pure standard library (struct, zlib): an oblique orthographic view of each
field side by side, points splatted as small squares, painter's order by
depth. Used for docs/images/demo_fields.png.
"""
import math, struct, sys, zlib


def read_ply(path):
    with open(path, "rb") as f:
        header = b""
        while not header.endswith(b"end_header\n"):
            header += f.readline()
        n = int([l for l in header.split(b"\n") if l.startswith(b"element vertex")][0].split()[2])
        data = f.read(15 * n)
    return [struct.unpack_from("<fffBBB", data, 15 * i) for i in range(n)]


def project(p, yaw=math.radians(60), pitch=math.radians(40)):
    x, y, z = p
    cx, sx = math.cos(yaw), math.sin(yaw)
    x, y = cx * x - sx * y, sx * x + cx * y
    cp, sp = math.cos(pitch), math.sin(pitch)
    y2, z2 = cp * y - sp * z, sp * y + cp * z
    return x, z2, y2  # screen x, screen y (up), depth


def write_png(path, w, h, rgb):
    raw = b"".join(b"\x00" + bytes(rgb[y * w * 3:(y + 1) * w * 3]) for y in range(h))
    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def main():
    out, files = sys.argv[1], sys.argv[2:]
    panel_w, panel_h = 520, 420
    w, h = panel_w * len(files), panel_h
    rgb = bytearray([255] * (w * h * 3))
    for k, path in enumerate(files):
        pts = read_ply(path)
        proj = [(project(p[:3]), p[3:]) for p in pts]
        xs = [q[0][0] for q in proj]; ys = [q[0][1] for q in proj]
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        s = 0.92 * min(panel_w / (x1 - x0 + 1e-9), panel_h / (y1 - y0 + 1e-9))
        ox = k * panel_w + (panel_w - s * (x1 - x0)) / 2
        oy = (panel_h - s * (y1 - y0)) / 2
        for (sx, sy, depth), col in sorted(proj, key=lambda q: -q[0][2]):
            px = int(ox + s * (sx - x0)); py = int(panel_h - 1 - (oy + s * (sy - y0)))
            for dy in (0, 1, 2):
                for dx in (0, 1, 2):
                    X, Y = px + dx, py + dy
                    if k * panel_w <= X < (k + 1) * panel_w and 0 <= Y < h:
                        i = 3 * (Y * w + X); rgb[i:i + 3] = bytes(col)
    write_png(out, w, h, rgb)


if __name__ == "__main__":
    main()
