#!/usr/bin/env python3
"""A larger packing made from a smaller one by mirror tiling: the box repeated NX x NY x NZ times,
every other copy mirrored across the shared wall, so the grains on both sides of a seam are mirror
images and nothing overlaps more than a wall contact did (twice its overlap, about 1e-4 of a radius
at 5 kPa). The packing keeps the source's density and contacts per grain; its seams are planes of
symmetry, which a speed benchmark does not see (bench/large_samples.py).

  bench/mirror_packing.py SOURCE OUT NX NY NZ
  bench/mirror_packing.py bench/peers/packing5k_14000.txt /tmp/packing_56000.txt 2 2 1

SOURCE and OUT are packing files: a header `# Lx=.. Ly=.. Lz=.. N=..` (walls at 0 and L), then one
grain per line, x y z r in SI.
"""
import re
import sys


def read_packing(path):
    try:
        with open(path) as f:
            header = f.readline()
            grains = [tuple(float(v) for v in line.split()) for line in f if line.strip()]
    except OSError as e:
        sys.exit(f"mirror_packing: {path}: cannot read ({e.strerror})")
    sizes = {k: float(v) for k, v in re.findall(r"(L[xyz])=([0-9.eE+-]+)", header)}
    if len(sizes) != 3 or any(len(g) != 4 for g in grains):
        sys.exit(f"mirror_packing: {path}: expected a header '# Lx=.. Ly=.. Lz=..' and rows 'x y z r'")
    return (sizes["Lx"], sizes["Ly"], sizes["Lz"]), grains


def mirrored(coordinate, length, tile):
    return tile * length + (length - coordinate if tile % 2 else coordinate)


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    source, out = sys.argv[1], sys.argv[2]
    try:
        tiles = [int(v) for v in sys.argv[3:6]]
    except ValueError:
        tiles = []
    if len(tiles) != 3 or min(tiles) < 1:
        sys.exit(f"mirror_packing: NX NY NZ: expected three whole numbers >= 1, got {sys.argv[3:6]}")
    box, grains = read_packing(source)
    n = len(grains) * tiles[0] * tiles[1] * tiles[2]
    with open(out, "w") as f:
        f.write(f"# Lx={box[0] * tiles[0]!r} Ly={box[1] * tiles[1]!r} Lz={box[2] * tiles[2]!r} N={n} "
                f"columns: x y z r (SI); walls at 0 and L*; {tiles[0]}x{tiles[1]}x{tiles[2]} mirror "
                f"tiles of {source}\n")
        for i in range(tiles[0]):
            for j in range(tiles[1]):
                for k in range(tiles[2]):
                    for x, y, z, r in grains:
                        f.write(f"{mirrored(x, box[0], i)!r} {mirrored(y, box[1], j)!r} "
                                f"{mirrored(z, box[2], k)!r} {r!r}\n")
    print(f"{out}: {n} grains")


if __name__ == "__main__":
    main()
