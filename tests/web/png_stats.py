"""png_stats.py FILE.png X0 Y0 X1 Y1 - prints "COLOURS FRACTION" of a PNG's rectangle: the
number of distinct colours and the share of pixels that differ from the most common one (the
background) by more than 24 in some channel.  The standard library only (zlib and the PNG
filters written out), so the page test needs no image package."""
import struct
import sys
import zlib
from collections import Counter


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), "8-bit RGB or RGBA only"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main():
    path, x0, y0, x1, y1 = sys.argv[1], *map(int, sys.argv[2:6])
    w, h, bpp, rows = read_png(path)
    px = [rows[y][x * bpp:x * bpp + 3] for y in range(y0, min(y1, h)) for x in range(x0, min(x1, w))]
    counts = Counter(px)
    bg = counts.most_common(1)[0][0]
    off = sum(n for c, n in counts.items() if max(abs(c[i] - bg[i]) for i in range(3)) > 24)
    print(len(counts), f"{off / max(1, len(px)):.4f}")


if __name__ == "__main__":
    main()
