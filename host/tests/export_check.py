#!/usr/bin/env python3
"""Independent check of `formwork export` outputs (run by host/tests/export_cli.rs).

Reads design.json with plain json and the outputs with third-party readers:
ezdxf for patterns.dxf, xml.etree for patterns.svg, and (with --chromium) a
headless Chromium screenshot of report.html decoded with zlib.

Checks: the DXF is R12 in millimetres with the pattern layers; per panel, the
area inside its sew line equals the design panel's area and every seam side's
sew-line length equals the design's (within 0.01 mm); both sides of each seam
are equal within 0.5 mm and carry the same number of notches (at least two);
string and cable attachment marks sit where the design's supports are; the SVG is 1:1 in millimetres and
its sew lines match the DXF's; the report renders without console messages
and its screenshot is not blank.

Exit status 0 when every check passes; otherwise the failures are printed.
"""
import json
import math
import struct
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import ezdxf

FAILURES = []


def check(cond, message):
    if not cond:
        FAILURES.append(message)
    return cond


def seam_letter(index):
    n, out = index + 1, ""
    while n > 0:
        n, r = divmod(n - 1, 26)
        out = chr(ord("A") + r) + out
    return out


def shoelace(points):
    return 0.5 * sum(
        points[i][0] * points[(i + 1) % len(points)][1]
        - points[(i + 1) % len(points)][0] * points[i][1]
        for i in range(len(points))
    )


def length(points, closed=False):
    pts = list(points) + ([points[0]] if closed else [])
    return sum(math.dist(pts[i], pts[i + 1]) for i in range(len(pts) - 1))


def design_expectations(design):
    """Per panel area (mm²) and per seam side sew length (mm) from design.json."""
    areas = {}
    for p in design["panels"]:
        v = p["vertices_2d"]
        a = 0.0
        for t in p["triangles"]:
            (x0, y0), (x1, y1), (x2, y2) = (v[t[0]], v[t[1]], v[t[2]])
            a += 0.5 * ((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))
        areas[f"P{p['id'] + 1}"] = abs(a) * 1e6
    sides = {}
    for s in design["seams"]:
        for k in range(2):
            v = design["panels"][s["panels"][k]]["vertices_2d"]
            pts = [[c * 1e3 for c in v[i]] for i in s["sides"][k]]
            sides[f"{seam_letter(s['id'])}{k + 1}"] = (
                f"P{s['panels'][k] + 1}",
                length(pts, s.get("closed", False)),
            )
    return areas, sides


def tag_of(entity):
    if entity.has_xdata("FORMWORK"):
        return entity.get_xdata("FORMWORK")[0].value
    return None


def check_dxf(path, areas, sides):
    doc = ezdxf.readfile(str(path))
    check(doc.dxfversion == "AC1009", f"DXF version {doc.dxfversion}, expected AC1009 (R12)")
    check(doc.header.get("$INSUNITS") == 4, "DXF $INSUNITS is not 4 (millimetres)")
    layers = {layer.dxf.name for layer in doc.layers}
    for name in ["CUT", "SEW", "NOTCH", "GRAIN", "TEXT"]:
        check(name in layers, f"DXF has no layer {name}")
    inserts = [e.dxf.name for e in doc.modelspace().query("INSERT")]
    check(sorted(inserts) == sorted(areas), f"DXF inserts {inserts}, panels {sorted(areas)}")
    sew_len, notches, loops = {}, {}, {}
    for name, expected_area in areas.items():
        block = doc.blocks.get(name)
        if not check(block is not None, f"DXF has no block {name}"):
            continue
        runs = []
        for e in block:
            if e.dxf.layer == "SEW" and e.dxftype() == "POLYLINE":
                pts = [(v.dxf.location.x, v.dxf.location.y) for v in e.vertices]
                runs.append(pts)
                tag = tag_of(e)
                if tag not in (None, "free"):
                    sew_len[tag] = length(pts)
            elif e.dxf.layer == "NOTCH":
                tag = tag_of(e)
                notches[tag] = notches.get(tag, 0) + 1
        loop = []
        for i, run in enumerate(runs):
            prev = runs[i - 1][-1]
            check(math.dist(prev, run[0]) < 1e-3, f"{name}: sew runs {i - 1} and {i} do not join")
            loop.extend(run[:-1])
        loops[name] = loop
        area = abs(shoelace(loop)) if len(loop) >= 3 else 0.0
        check(
            abs(area - expected_area) <= 0.05 + 1e-6 * expected_area,
            f"{name}: DXF sew-line area {area:.3f} mm², design {expected_area:.3f} mm²",
        )
        cuts = [e for e in block if e.dxf.layer == "CUT"]
        check(len(cuts) == 1 and cuts[0].is_closed, f"{name}: expected one closed cut line")
    for tag, (panel, expected) in sides.items():
        got = sew_len.get(tag)
        if check(got is not None, f"seam side {tag} ({panel}) missing from the DXF"):
            check(abs(got - expected) <= 0.01, f"seam side {tag}: DXF {got:.4f} mm, design {expected:.4f} mm")
    letters = sorted({t[:-1] for t in sides})
    for letter in letters:
        a, b = sew_len.get(letter + "1"), sew_len.get(letter + "2")
        if a is not None and b is not None:
            check(abs(a - b) <= 0.5, f"seam {letter}: sides {a:.3f} mm and {b:.3f} mm differ by more than 0.5 mm")
        na, nb = notches.get(letter + "1", 0), notches.get(letter + "2", 0)
        check(na == nb and na >= 2, f"seam {letter}: {na} and {nb} notches")
    return doc, sew_len, loops


def boundary_vertices(panel):
    """Panel-local vertices on the panel's boundary (edges used by one triangle)."""
    uses = {}
    for t in panel["triangles"]:
        for i in range(3):
            e = tuple(sorted((t[i], t[(i + 1) % 3])))
            uses[e] = uses.get(e, 0) + 1
    return sorted({v for e, n in uses.items() if n == 1 for v in e})


def marks_of(block, tag, kind):
    return [e for e in block if e.dxf.layer == "MARK" and e.dxftype() == kind and tag_of(e) == tag]


def check_marks(doc, design, loops):
    """String and cable attachment marks sit where design.json puts them.

    A string's mark (a circle on layer MARK tagged S<k>) is in the block of the
    first panel holding its vertex, at the vertex's flat position: checked
    without knowing the block's placement, by its distances to every sew-line
    vertex, which a rigid placement keeps. A cable's marks (polylines tagged C<k>)
    have, per panel, the flat length of the cable's steps between two vertices of
    that panel. Returns the number of marks checked.
    """
    supports = design.get("supports", {})
    panels = design["panels"]
    count = 0
    for k, st in enumerate(supports.get("strings", [])):
        tag, v = f"S{k + 1}", st["vertex"]
        owner = next((p for p in panels if v in p["sewn_vertices"]), None)
        if not check(owner is not None, f"string {tag}: vertex {v} is in no panel"):
            continue
        name = f"P{owner['id'] + 1}"
        circles = marks_of(doc.blocks.get(name), tag, "CIRCLE")
        if not check(len(circles) == 1, f"string {tag}: {len(circles)} circle marks in {name}, expected 1"):
            continue
        c = circles[0].dxf.center
        at = [x * 1e3 for x in owner["vertices_2d"][owner["sewn_vertices"].index(v)]]
        want = sorted(math.dist(at, [x * 1e3 for x in owner["vertices_2d"][i]]) for i in boundary_vertices(owner))
        got = sorted(math.dist((c.x, c.y), q) for q in loops.get(name, []))
        check(
            len(want) == len(got) and all(abs(a - b) <= 0.01 for a, b in zip(want, got)),
            f"string {tag}: mark in {name} is not at the design's attachment point",
        )
        count += 1
    for k, cable in enumerate(supports.get("cables", [])):
        tag, ring = f"C{k + 1}", cable["vertices"] + cable["vertices"][:1]
        total = 0.0
        for p in panels:
            local = {s: i for i, s in enumerate(p["sewn_vertices"])}
            want = sum(
                math.dist(p["vertices_2d"][local[a]], p["vertices_2d"][local[b]]) * 1e3
                for a, b in zip(ring, ring[1:])
                if a in local and b in local
            )
            name = f"P{p['id'] + 1}"
            lines = marks_of(doc.blocks.get(name), tag, "POLYLINE")
            got = sum(length([(q.dxf.location.x, q.dxf.location.y) for q in e.vertices]) for e in lines)
            check(abs(got - want) <= 0.01, f"cable {tag} in {name}: marked {got:.3f} mm, design {want:.3f} mm")
            count += len(lines)
            total += got
        check(total > 0.0, f"cable {tag}: no marks")
    return count


def check_svg(path, dxf_sew):
    root = ET.parse(path).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    w, h = root.get("width", ""), root.get("height", "")
    if check(w.endswith("mm") and h.endswith("mm"), f"SVG size {w} × {h} is not in mm"):
        vb = [float(x) for x in root.get("viewBox", "").split()]
        check(
            len(vb) == 4 and abs(vb[2] - float(w[:-2])) < 1e-6 and abs(vb[3] - float(h[:-2])) < 1e-6,
            f"SVG viewBox {vb} does not make one unit one millimetre ({w} × {h})",
        )
    seen = 0
    for el in root.iter(ns + "polyline"):
        if el.get("class") == "SEW" and el.get("data-tag"):
            pts = [tuple(map(float, p.split(","))) for p in el.get("points").split()]
            tag = el.get("data-tag")
            seen += 1
            if tag in dxf_sew:
                check(abs(length(pts) - dxf_sew[tag]) < 0.01, f"SVG seam side {tag} differs from the DXF")
    check(seen == len(dxf_sew), f"SVG has {seen} seam sides, DXF {len(dxf_sew)}")


def png_pixels(data):
    """Decodes an 8-bit RGB(A) non-interlaced PNG into rows of bytes."""
    check(data[:8] == b"\x89PNG\r\n\x1a\n", "screenshot is not a PNG")
    pos, idat, width, height, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            check(depth == 8 and ctype in (2, 6), f"unexpected PNG format depth {depth} type {ctype}")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 4 if ctype == 6 else 3
    raw, stride, rows, prev = zlib.decompress(idat), width * bpp, [], bytearray(width * bpp)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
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
    return width, height, bpp, rows


def check_report(path, chromium):
    with tempfile.TemporaryDirectory() as tmp:
        shot = Path(tmp) / "report.png"
        proc = subprocess.run(
            [chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--no-first-run",
             "--disable-background-networking", "--enable-logging=stderr", "--v=0",
             f"--user-data-dir={tmp}/profile", "--window-size=1280,2000",
             f"--screenshot={shot}", path.resolve().as_uri()],
            capture_output=True, text=True, timeout=120,
        )
        console = [l for l in proc.stderr.splitlines() if ":CONSOLE" in l]
        check(not console, f"report.html logged console messages: {console}")
        if not check(shot.exists(), f"chromium wrote no screenshot (exit {proc.returncode}): {proc.stderr[-500:]}"):
            return
        width, height, bpp, rows = png_pixels(shot.read_bytes())
        colours, dark = set(), 0
        for row in rows[::4]:
            for x in range(0, width * bpp, 4 * bpp):
                px = row[x : x + 3]
                colours.add(px)
                dark += sum(px) < 600
        check(len(colours) > 20 and dark > 1000, f"screenshot looks blank: {len(colours)} colours, {dark} non-white samples")


def main():
    if len(sys.argv) < 3:
        print("usage: export_check.py DESIGN.json OUT_DIR [--chromium PATH]", file=sys.stderr)
        return 2
    design = json.loads(Path(sys.argv[1]).read_text())
    out = Path(sys.argv[2])
    areas, sides = design_expectations(design)
    doc, sew, loops = check_dxf(out / "patterns.dxf", areas, sides)
    marks = check_marks(doc, design, loops)
    check_svg(out / "patterns.svg", sew)
    if "--chromium" in sys.argv:
        check_report(out / "report.html", sys.argv[sys.argv.index("--chromium") + 1])
    for f in FAILURES:
        print("FAIL:", f)
    print(f"checked {len(areas)} panels, {len(sides) // 2} seams, {marks} marks: {len(FAILURES)} failures")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
