#!/usr/bin/env python3
"""Writes a big glTF scene for measuring cloudsky-sim's loader (issue 27): a terrain of
TILES x TILES meshes, each a grid of SIDE x SIDE vertices (float POSITION, NORMAL, TEXCOORD_0,
UNSIGNED_INT indices) under a node of its own, in one .glb. Not committed (hundreds of MB):

    tests/data/gltf/make_big_scene.py OUT.glb [TILES] [SIDE]      # default 8 313: 375 MiB

then e.g.  /usr/bin/time -v cloudsky-sim --headless --width 160 --height 90 --frames 1 \\
               --scene OUT.glb --camera 0,3000,9000 --pitch -20
"""
import array
import json
import math
import struct
import sys


def tile(tx, ty, side, size):
    """Positions, normals, uvs (array('f')) and indices (array('I')) of one tile, in metres
    relative to its node (the tile's corner)."""
    pos, nrm, uv = array.array("f"), array.array("f"), array.array("f")
    step = size / (side - 1)
    for j in range(side):
        z = j * step
        wz = ty * size + z
        for i in range(side):
            x = i * step
            wx = tx * size + x
            h = 300.0 * math.sin(wx * 0.0011) * math.cos(wz * 0.0013) + 80.0 * math.sin(wx * 0.007 + wz * 0.005)
            dx = 300.0 * 0.0011 * math.cos(wx * 0.0011) * math.cos(wz * 0.0013) + 80.0 * 0.007 * math.cos(wx * 0.007 + wz * 0.005)
            dz = -300.0 * 0.0013 * math.sin(wx * 0.0011) * math.sin(wz * 0.0013) + 80.0 * 0.005 * math.cos(wx * 0.007 + wz * 0.005)
            inv = 1.0 / math.sqrt(dx * dx + 1.0 + dz * dz)
            pos.extend((x, h + 400.0, z))
            nrm.extend((-dx * inv, inv, -dz * inv))
            uv.extend((i / (side - 1), j / (side - 1)))
    idx = array.array("I")
    for j in range(side - 1):
        row, nxt = j * side, (j + 1) * side
        for i in range(side - 1):
            a, b, c, d = row + i, row + i + 1, nxt + i, nxt + i + 1
            idx.extend((a, c, b, b, c, d))
    return pos, nrm, uv, idx


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    tiles = int(sys.argv[2]) if len(sys.argv) > 2 else 8
    side = int(sys.argv[3]) if len(sys.argv) > 3 else 313
    size = 2000.0  # metres a tile
    doc = {"asset": {"version": "2.0", "generator": "cloudsky tests/data/gltf/make_big_scene.py"},
           "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "accessors": [], "bufferViews": [],
           "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.35, 0.45, 0.25, 1.0]}}]}
    with open(out + ".bin.tmp", "wb") as bin_file:
        offset = 0
        for ty in range(tiles):
            for tx in range(tiles):
                pos, nrm, uv, idx = tile(tx, ty, side, size)
                first = len(doc["accessors"])
                for data, kind, comps in ((pos, "VEC3", 3), (nrm, "VEC3", 3), (uv, "VEC2", 2), (idx, "SCALAR", 1)):
                    raw = data.tobytes()
                    doc["bufferViews"].append({"buffer": 0, "byteOffset": offset, "byteLength": len(raw)})
                    acc = {"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5125 if kind == "SCALAR" else 5126,
                           "count": len(data) // comps, "type": kind}
                    if data is pos:
                        acc["min"] = [min(pos[0::3]), min(pos[1::3]), min(pos[2::3])]
                        acc["max"] = [max(pos[0::3]), max(pos[1::3]), max(pos[2::3])]
                    doc["accessors"].append(acc)
                    bin_file.write(raw)
                    offset += len(raw)
                doc["meshes"].append({"primitives": [{"attributes": {"POSITION": first, "NORMAL": first + 1,
                                                                     "TEXCOORD_0": first + 2},
                                                      "indices": first + 3, "material": 0}]})
                doc["nodes"].append({"mesh": len(doc["meshes"]) - 1,
                                     "translation": [(tx - tiles / 2) * size, 0.0, (ty - tiles / 2) * size]})
                doc["scenes"][0]["nodes"].append(len(doc["nodes"]) - 1)
                print(f"tile {tx},{ty}: {offset / 2**20:.0f} MiB", file=sys.stderr, end="\r")
    doc["buffers"] = [{"byteLength": offset}]
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    pad = -offset % 4
    with open(out, "wb") as f, open(out + ".bin.tmp", "rb") as bin_file:
        f.write(b"glTF" + struct.pack("<II", 2, 12 + 8 + len(text) + 8 + offset + pad))
        f.write(struct.pack("<I", len(text)) + b"JSON" + text)
        f.write(struct.pack("<I", offset + pad) + b"BIN\0")
        while True:
            chunk = bin_file.read(1 << 24)
            if not chunk:
                break
            f.write(chunk)
        f.write(b"\0" * pad)
    import os
    os.remove(out + ".bin.tmp")
    print(f"\n{out}: {tiles * tiles} tiles, {tiles * tiles * side * side} vertices, "
          f"{tiles * tiles * 2 * (side - 1) ** 2} triangles, {(12 + 8 + len(text) + 8 + offset + pad) / 2**20:.0f} MiB",
          file=sys.stderr)


if __name__ == "__main__":
    main()
