#!/usr/bin/env python3
"""Writes the committed seed corpus, tests/fuzz/corpus/<target>/: small valid inputs for each
parser, hand-written here (no copies of external data). Run again after changing it:
    python3 tests/fuzz/make_seeds.py
`make fuzz` adds data/*.json and the files the test suite writes (scripts/fuzz.sh)."""
import base64
import gzip
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")

POS = [(0.5, -1.25, 2.0), (0.001, 3.5, -7.0), (-2.75, 0.0, 0.125), (100.5, -0.0625, 9.0)]
RAD = [0.5, 0.25, 1.5, 2.0]
STR = [1.0, -0.5, 2.25, 0.75]
VEL = [(1, 2, 3), (-1, 0.5, 0), (0, 0, -9.75), (4, -4, 0.25)]


def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


# ---- scenes --------------------------------------------------------------------------------
put("scene", "minimal.json", '{"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "nodes": [[0, 0, 0, 1]]}')
put("scene", "full.json", """{
  "camera": {"position": [0, 0.6, 6.0], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 38, "width": 64, "height": 48},
  "field": {"kernel": "blinn", "mode": "ratio", "threshold": 0.35, "sharpness": 3},
  "nodes": [[-0.85, -0.25, 0.0, 1.45], [0.9, -0.15, 0.2, 1.3, 2], [0.05, 0.75, -0.25, 1.2, 0.9]],
  "lights": [{"direction": [1, 1, 1], "color": [1, 0.9, 0.8]}, {"direction": [-1, 0, 1]}],
  "material": {"color": [0.82, 0.42, 0.28], "ambient": [0.1, 0.1, 0.1], "specular": 0.4, "shininess": 64},
  "background": {"top": [0.3, 0.4, 0.5], "bottom": [0, 0, 0]},
  "render": {"tile": 8, "method": "interval", "newton_tolerance": 1e-4, "hit_tolerance": 1e-5,
             "max_iterations": 20, "interval_budget": 1000}
}""")
put("scene", "sum_negative.json", '{"camera": {"position": [0, 0, -5], "look_at": [0, 0, 0], "up": [1, 0, 0]},'
    ' "field": {"kernel": "wyvill", "mode": "sum", "threshold": 0.2},'
    ' "nodes": [[0, 0, 0, 2], [0.5, 0, 0, 1, -0.5], [1e3, -1e3, 0.5, 1e-3, 1]], "render": {"method": "newton"}}')
put("scene", "nodes_file.json", '{"camera": {"position": [0, 0, 9], "look_at": [0, 0, 0]}, "nodes": [],'
    ' "nodes_file": {"path": "lattice.csv", "radius": 0.6, "strength": 0.8}}')
put("scene", "escapes.json", '{"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},\n'
    ' "field": {"kernel": "po\\u006cy6"}, "nodes": [[0e0, -0.0, 1E-2, 1.5e+0]]}')

# The nodes array is parsed on its own (host/scene/node_array.cpp): numbers in every JSON
# spelling and spacing, a later duplicate key (escaped).
put("scene", "node_numbers.json", '{"camera": {"position": [0, 0, 9], "look_at": [0, 0, 0]}, "nodes": [\n'
    ' [-0, 4.9e-324, 1e-400, 2.5E+1, 123456789012345678], [0.5,\t-1e2 ,3\r,1]]}')
put("scene", "duplicate_nodes.json", '{"camera": {"position": [0, 0, 9], "look_at": [0, 0, 0]}, "nodes": [[9, 9, 9, 9]],'
    ' "nod\\u0065s": [[1, 2, 3, 0.5]]}')

# ---- VTK -----------------------------------------------------------------------------------
def num(v):
    return repr(float(v))


vtk = "# vtk DataFile Version 3.0\nknown particles\nASCII\n\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
vtk += "\n".join(" ".join(num(c) for c in p) for p in POS) + "\n"
vtk += "CELLS 4 8\n1 0\n1 1\n1 2\n1 3\nCELL_TYPES 4\n1 1 1 1\n\nPOINT_DATA 4\nSCALARS id int 1\nLOOKUP_TABLE default\n0 1 2 3\n"
vtk += "SCALARS radius float\nLOOKUP_TABLE default\n" + "\n".join(num(r) for r in RAD) + "\n"
vtk += "FIELD FieldData 2\nstrength 1 4 double\n" + " ".join(num(s) for s in STR) + "\n"
vtk += "velocity 3 4 float\n" + "\n".join(" ".join(num(c) for c in v) for v in VEL) + "\n"
vtk += "CELL_DATA 4\nSCALARS radius float 1\nLOOKUP_TABLE default\n-9 -9 -9 -9\n"
put("particles_vtk", "ascii_grid.vtk", vtk)

b = b"# vtk DataFile Version 4.1\nbinary\nBINARY\nDATASET POLYDATA\nPOINTS 4 double\n"
b += b"".join(struct.pack(">3d", *p) for p in POS)
b += b"\nVERTICES 4 8\n" + b"".join(struct.pack(">2i", 1, i) for i in range(4))
b += b"\nPOINT_DATA 4\nSCALARS flags unsigned_char 1\nLOOKUP_TABLE default\n\n \t\r"
b += b"\nVECTORS velocity float\n" + b"".join(struct.pack(">3f", *v) for v in VEL)
b += b"\nMETADATA\nINFORMATION 0\n\nSCALARS strength double 1\nLOOKUP_TABLE default\n" + struct.pack(">4d", *STR)
b += b"\nFIELD FieldData 1\nradius 1 4 float\n" + struct.pack(">4f", *RAD) + b"\n"
put("particles_vtk", "binary_polydata.vtk", b)

b = b"# vtk DataFile Version 5.1\nv5\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
b += b"".join(struct.pack(">3f", *p) for p in POS)
b += b"\nCELLS 5 4\nOFFSETS vtktypeint64\n" + struct.pack(">5q", 0, 1, 2, 3, 4)
b += b"\nCONNECTIVITY vtktypeint64\n" + struct.pack(">4q", 0, 1, 2, 3)
b += b"\nCELL_TYPES 4\n" + struct.pack(">4i", 1, 1, 1, 1) + b"\n"
put("particles_vtk", "binary_v5.vtk", b)

# ---- BGEO (classic V5, big-endian) ------------------------------------------------------------
def bgeo(attributes):
    defs = [("id", 1, 1), ("pscale", 0, 1), ("v", 5, 3), ("strength", 0, 1), ("name", 4, 1)] if attributes else []
    s = b"BgeoV" + struct.pack(">i", 5) + struct.pack(">8i", len(POS), 0, 0, 0, len(defs), 0, 0, 0)
    for name, typ, size in defs:
        s += struct.pack(">H", len(name)) + name.encode() + struct.pack(">Hi", size, typ)
        if typ == 4:
            s += struct.pack(">i", 2) + struct.pack(">H", 3) + b"abc" + struct.pack(">H", 1) + b"d"
        else:
            s += struct.pack(">%di" % size, *([0] * size))
    for i, p in enumerate(POS):
        s += struct.pack(">4f", *p, 1.0)
        if attributes:
            s += struct.pack(">i", i) + struct.pack(">f", RAD[i]) + struct.pack(">3f", *VEL[i])
            s += struct.pack(">f", STR[i]) + struct.pack(">i", i % 2)
    return s + b"\x00\xff"


put("particles_bgeo", "raw_attributes.bgeo", bgeo(True))
put("particles_bgeo", "raw_positions.bgeo", bgeo(False))
put("particles_bgeo", "gzip_attributes.bgeo", gzip.compress(bgeo(True), mtime=0))

# ---- PLY -------------------------------------------------------------------------------------
ply = ("ply\nformat ascii 1.0\ncomment known particles\nelement vertex 4\nproperty float x\nproperty float y\n"
       "property float z\nproperty uchar red\nproperty list uchar int extra\nproperty float radius\n"
       "property float strength\nproperty float vx\nproperty float vy\nproperty float vz\n"
       "element face 2\nproperty list uchar int vertex_indices\nend_header\n")
for i, p in enumerate(POS):
    ply += " ".join(num(c) for c in p) + " 255 " + ("2 7 8" if i % 2 else "0") + " " + num(RAD[i]) + " " + num(STR[i])
    ply += " " + " ".join(num(c) for c in VEL[i]) + "\n"
ply += "3 0 1 2\n3 1 2 3\n"
put("particles_ply", "ascii.ply", ply)
for big in (False, True):
    e = ">" if big else "<"
    s = ("ply\nformat %s 1.0\nelement material 2\nproperty list uchar short tags\nproperty double shine\n"
         "element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty short pad\n"
         "property float radius\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
         % ("binary_big_endian" if big else "binary_little_endian")).encode()
    for m in range(2):
        s += struct.pack(e + "B", m + 1) + b"".join(struct.pack(e + "h", k) for k in range(m + 1)) + struct.pack(e + "d", 0.5)
    for i, p in enumerate(POS):
        s += struct.pack(e + "3d", *p) + struct.pack(e + "h", -1) + struct.pack(e + "f", RAD[i])
    s += struct.pack(e + "B", 3) + struct.pack(e + "3I", 0, 1, 2)
    put("particles_ply", "binary_%s.ply" % ("be" if big else "le"), s)

# ---- XYZ, CSV --------------------------------------------------------------------------------
put("particles_xyz", "four.xyz", b"".join(struct.pack("<3f", *p) for p in POS))
csv = "id, Z ,x,y,radius,strength,vx,vy,vz\r\n# a comment\r\n"
for i, p in enumerate(POS):
    csv += ",".join([str(i), num(p[2]), num(p[0]), num(p[1]), num(RAD[i]), num(STR[i])] + [num(c) for c in VEL[i]]) + "\r\n"
put("particles_csv", "columns.csv", csv)
put("particles_csv", "plain.csv", "x,y,z\n1,2,3\n\n4,5,6\n+7,-8e-1,9.5\n")

# ParaView's CSV export (quoted names, NAME:k components), and ';' with a decimal comma.
pv = '"Points:0","Points:1","Points:2","radius","velocity:0","velocity:1","velocity:2","Point ID"\n'
for i, p in enumerate(POS):
    pv += ",".join([num(c) for c in p] + [num(RAD[i])] + [num(c) for c in VEL[i]] + [str(i)]) + "\n"
put("particles_csv", "paraview.csv", pv)
sc = "\ufeffx;y;z;pscale;strength\n".encode("utf-8").decode("latin-1")
for i, p in enumerate(POS):
    sc += ";".join(num(c).replace(".", ",") for c in list(p) + [RAD[i], STR[i]]) + "\n"
put("particles_csv", "semicolon.csv", sc.encode("latin-1"))
put("particles_csv", "tab.csv", "Points_0\tPoints_1\tPoints_2\n1\t2\t3\n4\t5\t6\n")


# ---- VTK XML (.vtu / .vtp) --------------------------------------------------------------------
def lz4_block(data):
    """A greedy LZ4 block (the raw block format vtkLZ4DataCompressor writes): literals and matches."""
    out, i, lit, last = bytearray(), 0, 0, {}

    def length(n):
        return bytes([255] * ((n - 15) // 255) + [(n - 15) % 255]) if n >= 15 else b""

    def sequence(end, offset=0, match=0):
        literals = data[lit:end]
        token = (min(len(literals), 15) << 4) | (min(match - 4, 15) if offset else 0)
        out.extend(bytes([token]) + length(len(literals)) + literals)
        if offset:
            out.extend(struct.pack("<H", offset) + length(match - 4))

    while i + 4 <= len(data) - 5:
        j = last.get(data[i:i + 4])
        last[data[i:i + 4]] = i
        if j is None or i - j > 65535:
            i += 1
            continue
        m = 4
        while i + m < len(data) - 5 and data[j + m] == data[i + m]:
            m += 1
        sequence(i, i - j, m)
        i += m
        lit = i
    sequence(len(data))
    return bytes(out)


def vtk_xml(fmt, dataset="UnstructuredGrid", big=False, header64=False, zlib_blocks=0, appended="raw", pieces=1, lz4=False):
    """fmt: ascii | binary | appended; zlib_blocks: block size (0: uncompressed); lz4: LZ4 blocks instead of zlib."""
    e = ">" if big else "<"
    hfmt = e + ("Q" if header64 else "I")
    appended_bytes = [b""]

    def payload(data, b64):
        if zlib_blocks:
            compress = lz4_block if lz4 else zlib.compress
            blocks = [compress(data[k:k + zlib_blocks]) for k in range(0, len(data), zlib_blocks)]
            head = struct.pack(hfmt, len(blocks)) + struct.pack(hfmt, zlib_blocks) + struct.pack(hfmt, len(data) % zlib_blocks)
            head += b"".join(struct.pack(hfmt, len(z)) for z in blocks)
            body = b"".join(blocks)
        else:
            head, body = struct.pack(hfmt, len(data)), data
        return base64.b64encode(head) + base64.b64encode(body) if b64 else head + body

    def array(name, typ, comps, values):
        code = {"Float32": "f", "Float64": "d", "Int32": "i"}[typ]
        tag = '<DataArray type="%s" Name="%s" NumberOfComponents="%d" format="%s"' % (typ, name, comps, fmt)
        if fmt == "appended":
            tag += ' offset="%d"/>\n' % len(appended_bytes[0])
            appended_bytes[0] += payload(struct.pack(e + "%d%s" % (len(values), code), *values), appended == "base64")
            return tag
        if fmt == "ascii":
            return tag + ">" + " ".join(num(v) for v in values) + "</DataArray>\n"
        return tag + ">\n" + payload(struct.pack(e + "%d%s" % (len(values), code), *values), True).decode() + "\n</DataArray>\n"

    s = '<?xml version="1.0"?>\n<!-- seed -->\n<VTKFile type="%s" version="1.0" byte_order="%s" header_type="%s"%s>\n<%s>\n' % (
        dataset, "BigEndian" if big else "LittleEndian", "UInt64" if header64 else "UInt32",
        ' compressor="%s"' % ("vtkLZ4DataCompressor" if lz4 else "vtkZLibDataCompressor") if zlib_blocks else "", dataset)
    for k in range(pieces):
        lo, hi = len(POS) * k // pieces, len(POS) * (k + 1) // pieces
        s += '<Piece NumberOfPoints="%d">\n<PointData>\n' % (hi - lo)
        s += array("id", "Int32", 1, list(range(lo, hi)))
        s += array("radius", "Float32", 1, RAD[lo:hi]) + array("strength", "Float64", 1, STR[lo:hi])
        s += array("velocity", "Float32", 3, [c for v in VEL[lo:hi] for c in v])
        s += "</PointData>\n<Points>\n" + array("Points", "Float32", 3, [c for p in POS[lo:hi] for c in p]) + "</Points>\n</Piece>\n"
    s += "</%s>\n" % dataset
    out = s.encode()
    if fmt == "appended":
        out += ('<AppendedData encoding="%s">\n _' % appended).encode() + appended_bytes[0] + b"\n</AppendedData>\n"
    return out + b"</VTKFile>\n"


put("particles_vtu", "ascii.vtu", vtk_xml("ascii"))
put("particles_vtu", "ascii_polydata_pieces.vtu", vtk_xml("ascii", "PolyData", pieces=2))
put("particles_vtu", "binary.vtu", vtk_xml("binary"))
put("particles_vtu", "binary_be64.vtu", vtk_xml("binary", big=True, header64=True))
put("particles_vtu", "binary_zlib.vtu", vtk_xml("binary", zlib_blocks=16))
put("particles_vtu", "appended_raw.vtu", vtk_xml("appended", "PolyData"))
put("particles_vtu", "appended_raw_zlib64.vtu", vtk_xml("appended", header64=True, zlib_blocks=20, pieces=2))
put("particles_vtu", "appended_base64_be.vtu", vtk_xml("appended", big=True, appended="base64"))
put("particles_vtu", "appended_base64_zlib.vtu", vtk_xml("appended", zlib_blocks=32, appended="base64"))
put("particles_vtu", "binary_lz4.vtu", vtk_xml("binary", zlib_blocks=24, lz4=True))
put("particles_vtu", "appended_raw_lz4_64.vtu", vtk_xml("appended", header64=True, zlib_blocks=1000, lz4=True))


# ---- NumPy .npy ----------------------------------------------------------------------------
def npy(descr, radius, fortran=False, version=1):
    rows = [list(p) + ([RAD[i]] if radius else []) for i, p in enumerate(POS)]
    cols = len(rows[0])
    head = "{'descr': '%s', 'fortran_order': %s, 'shape': (%d, %d), }" % (descr, fortran, len(rows), cols)
    prefix = 10 if version == 1 else 12
    head += " " * ((64 - (prefix + len(head) + 1) % 64) % 64) + "\n"
    s = b"\x93NUMPY" + bytes([version, 0]) + struct.pack("<H" if version == 1 else "<I", len(head)) + head.encode()
    values = [rows[i][k] for k in range(cols) for i in range(len(rows))] if fortran else [v for r in rows for v in r]
    return s + struct.pack(descr[0] + "%d%s" % (len(values), "f" if descr[2] == "4" else "d"), *values)


put("particles_npy", "f4.npy", npy("<f4", False))
put("particles_npy", "f8_radius.npy", npy("<f8", True))
put("particles_npy", "be_f4_fortran_v2.npy", npy(">f4", True, fortran=True, version=2))
put("particles_npy", "be_f8_v3.npy", npy(">f8", False, version=3))

# ---- meshes ----------------------------------------------------------------------------------
CUBE_V = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
CUBE_F = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
obj = "# unit cube, quads\no cube\n" + "".join("v %g %g %g\n" % v for v in CUBE_V)
obj += "vn 0 0 1\nvt 0 0\ns off\n" + "".join("f %d %d %d %d\n" % f for f in CUBE_F)
put("mesh_obj", "cube.obj", obj)
put("mesh_obj", "tetra_slashes.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 1 0 0\n"
    "f 1/1/1 3/1/1 2/1/1\nf 1//1 2//1 4//1\nf -4/1 -1/1 -2/1\nf 2 3 4\n")
ply = ("ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 6\nproperty list uchar int vertex_indices\nend_header\n")
ply += "".join("%g %g %g\n" % v for v in CUBE_V) + "".join("4 %d %d %d %d\n" % tuple(i - 1 for i in f) for f in CUBE_F)
put("mesh_ply", "cube_ascii.ply", ply)
s = (b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
     b"element face 4\nproperty list uchar uint vertex_indices\nend_header\n")
s += b"".join(struct.pack("<3f", *v) for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)])
for f in [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]:
    s += struct.pack("<B3I", 3, *f)
put("mesh_ply", "tetra_binary.ply", s)
