#!/usr/bin/python3
"""A contact sheet of the committed scenarios' plots: one picture per scenario, half size.

    scripts/contact_sheet.py OUT_DIR SHEET.png [--sweep DIR]...

OUT_DIR holds the results of `baleka run scenarios/*.yaml scenarios/faults/*.yaml` (one folder
per scenario); each scenario gives the plot that says most about it: the foot's path for a
tracking run, every hop for a hopping one, the leg's angle for the free swing, the currents
for a current-tracking one, the leg radius for a spring-damper or force run, else the
height. Each --sweep DIR adds its plot.png
and panels.png. Thumbnails are box-filtered to half size, four to a row, and the sheet is
written as an 8-bit RGB PNG. The standard library only: zlib reads and writes the PNGs
(8-bit RGB, non-interlaced, as baleka writes them).
"""
import os
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour != 2 or interlace != 0:
                raise ValueError(f"{path}: not 8-bit RGB non-interlaced")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride = zlib.decompress(idat), 3 * w
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(3, stride):
                line[i] = (line[i] + line[i - 3]) & 255
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif f == 3:
            for i in range(stride):
                left = line[i - 3] if i >= 3 else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - 3] if i >= 3 else 0
                b, c = prev[i], prev[i - 3] if i >= 3 else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        rows.append(line)
        prev = line
    return w, h, rows


def half(w, h, rows):
    """Box-filtered to half size."""
    out = []
    for y in range(0, h - 1, 2):
        a, b = rows[y], rows[y + 1]
        line = bytearray(3 * (w // 2))
        for x in range(w // 2):
            for c in range(3):
                i = 6 * x + c
                line[3 * x + c] = (a[i] + a[i + 3] + b[i] + b[i + 3] + 2) >> 2
        out.append(line)
    return w // 2, h // 2, out


def write_png(path, w, h, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + \
            struct.pack(">I", zlib.crc32(kind + body) & 0xffffffff)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def pick(folder):
    plots = os.path.join(folder, "plots")
    name = os.path.basename(folder)
    order = ["path.png", "hops.png", "swing.png"]
    if "current" in name:
        order.append("currents.png")
    if "spring" in name or "force" in name:
        order.append("radius.png")
    order.append("height.png")
    for p in order:
        if os.path.exists(os.path.join(plots, p)):
            return os.path.join(plots, p)
    return None


def main():
    args = sys.argv[1:]
    if len(args) < 2 or "-h" in args or "--help" in args:
        print(__doc__)
        return 0 if "-h" in args or "--help" in args else 2
    out_dir, sheet, sweeps = args[0], args[1], []
    rest = args[2:]
    while rest:
        if rest[0] == "--sweep" and len(rest) > 1:
            sweeps.append(rest[1])
            rest = rest[2:]
        else:
            print(f"contact_sheet: unexpected {rest[0]}", file=sys.stderr)
            return 2
    files = []
    for d in sorted(os.listdir(out_dir)):
        p = pick(os.path.join(out_dir, d))
        if p:
            files.append(p)
    for s in sweeps:
        files += [os.path.join(s, f) for f in ("plot.png", "panels.png")
                  if os.path.exists(os.path.join(s, f))]
    if not files:
        print(f"contact_sheet: no plots under {out_dir}", file=sys.stderr)
        return 2
    thumbs = []
    for i, f in enumerate(files):
        print(f"[{i + 1}/{len(files)}] {f}", file=sys.stderr)
        thumbs.append(half(*read_png(f)))
    cols = 4
    cell_w = max(t[0] for t in thumbs)
    row_h = []
    for r in range(0, len(thumbs), cols):
        row_h.append(max(t[1] for t in thumbs[r:r + cols]))
    W, H = cols * cell_w, sum(row_h)
    sheet_rows = [bytearray(b"\xff" * (3 * W)) for _ in range(H)]
    y0 = 0
    for r, rh in enumerate(row_h):
        for c, (w, h, rows) in enumerate(thumbs[r * cols:(r + 1) * cols]):
            for y in range(h):
                sheet_rows[y0 + y][3 * c * cell_w:3 * (c * cell_w + w)] = rows[y]
        y0 += rh
    write_png(sheet, W, H, sheet_rows)
    print(f"{sheet}: {len(files)} plots, {W}x{H}, {os.path.getsize(sheet) // 1024} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
