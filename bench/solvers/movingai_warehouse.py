#!/usr/bin/env python3
"""Writes a MovingAI-style warehouse map `warehouse-C-R-L-H-W.map`.

The MovingAI benchmark names warehouse maps by five numbers: C shelf columns, R shelf
rows, shelf length L, shelf height H, corridor width W. Read off the two maps shipped in
data/maps/movingai (warehouse-10-20-10-2-1 and warehouse-20-40-10-2-1, which this script
reproduces byte for byte, checked with --check): a one-cell wall border, an open margin of
2.5*C cells left and right of the shelf block, W-wide corridors between and around the
shelves. We use it for warehouse-20-40-10-2-2 (lacam3's 10,000-agent map, not in data/):
  python3 bench/solvers/movingai_warehouse.py 20 40 10 2 2 > /tmp/warehouse-20-40-10-2-2.map
"""
import sys


def warehouse(cols, rows, length, height, width):
    margin = cols * 5 // 2
    inner_w = 2 * margin + cols * length + (cols - 1) * width
    inner_h = rows * height + (rows + 1) * width
    grid = [["."] * inner_w for _ in range(inner_h)]
    for r in range(rows):
        top = width + r * (height + width)
        for c in range(cols):
            left = margin + c * (length + width)
            for y in range(top, top + height):
                for x in range(left, left + length):
                    grid[y][x] = "T"
    lines = ["T" * (inner_w + 2)] + ["T" + "".join(row) + "T" for row in grid] + ["T" * (inner_w + 2)]
    header = f"type octile\nheight {inner_h + 2}\nwidth {inner_w + 2}\nmap\n"
    return header + "\n".join(lines) + "\n"


def main(argv):
    if len(argv) >= 2 and argv[1] == "--check":
        import pathlib
        for path in argv[2:]:
            name = pathlib.Path(path).stem
            params = [int(x) for x in name.split("-")[1:]]
            ok = warehouse(*params) == pathlib.Path(path).read_text()
            print(f"{path}: {'identical' if ok else 'DIFFERENT'}")
            if not ok:
                return 1
        return 0
    if len(argv) != 6:
        print(__doc__, file=sys.stderr)
        return 2
    sys.stdout.write(warehouse(*[int(x) for x in argv[1:]]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
