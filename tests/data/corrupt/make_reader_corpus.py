#!/usr/bin/env python3
"""Write the named corrupt corpora of the readers of outside data (TM-25, IES, EULUMDAT,
manifest, glTF) into tests/data/corrupt/<reader>/. Each file is one way a file can be
wrong, most of them a reproducer of issue 15; tests/*/test_reader_corpus.cpp reads each
with its reader and asserts the message listed for it in <reader>/expected.tsv. The valid
files they start from are in tests/data/seeds/ (exports of the test suite's sample file).

    python3 tests/data/corrupt/make_reader_corpus.py     (standard library only)
"""
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
SEEDS = os.path.join(HERE, "..", "seeds")


def write(reader, name, data):
    os.makedirs(os.path.join(HERE, reader), exist_ok=True)
    if isinstance(data, str):
        data = data.encode("latin-1")
    with open(os.path.join(HERE, reader, name), "wb") as f:
        f.write(data)


def seed(reader, name):
    with open(os.path.join(SEEDS, reader, name), "rb") as f:
        return f.read()


# --- IES LM-63: header, TILT, then numbers (counts, multiplier, angles, candela) ---------
IES_HEAD = "IESNA:LM-63-2002\n[TEST] corrupt corpus\nTILT=NONE\n"


def ies(numbers_line1, rest="1 1 0\n0 90\n0\n100 50\n"):
    return IES_HEAD + numbers_line1 + "\n" + rest


def make_ies():
    w = lambda n, d: write("ies", n, d)
    w("empty.ies", "")
    w("png_signature.ies", b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    w("no_tilt.ies", "IESNA:LM-63-2002\n[TEST] no tilt line\n1 -1 1 2 1 1 2 0 0 0\n")
    w("tilt_include.ies", "IESNA:LM-63-2002\nTILT=INCLUDE\n1\n2\n0 90\n1 1\n")
    w("keyword_unclosed.ies", "IESNA:LM-63-2002\n[TEST corrupt\nTILT=NONE\n")
    # Bytes that are not text where a line is quoted (issue 33: Python's read_ies raised
    # UnicodeDecodeError on the message): quoted as \xNN.
    w("binary_keyword.ies", b"IESNA:LM-63-2002\n[TEST\xff\xfe\x00\x01\x89PNG\nTILT=NONE\n")
    w("binary_number.ies", (IES_HEAD + "1 -1 1 2 1 1 2 0 0 ").encode() + b"\xff\xfe\x01\n")
    # The issue's reproducer: 10^6 x 10^6 angles declared by a file of a few hundred bytes.
    w("counts_bomb.ies", ies("1 -1 1 1000000 1000000 1 2 0 0 0"))
    w("count_fraction.ies", ies("1 -1 1 2.5 1 1 2 0 0 0"))
    w("count_zero.ies", ies("1 -1 1 0 1 1 2 0 0 0"))
    w("multiplier_1e308.ies", ies("1 -1 1e308 2 1 1 2 0 0 0"))
    w("multiplier_negative.ies", ies("1 -1 -1 2 1 1 2 0 0 0"))
    w("photometric_type_4.ies", ies("1 -1 1 2 1 4 2 0 0 0"))
    w("units_type_3.ies", ies("1 -1 1 2 1 1 3 0 0 0"))
    w("not_a_number.ies", ies("1 -1 1 2 1 1 2 0 0 0", "1 1 0\n0 90\n0\n100 fifty\n"))
    w("nan_value.ies", ies("1 -1 1 2 1 1 2 0 0 0", "1 1 0\n0 90\n0\n100 nan\n"))
    w("angles_descending.ies", ies("1 -1 1 2 1 1 2 0 0 0", "1 1 0\n45 10\n0\n100 50\n"))
    w("negative_candela.ies", ies("1 -1 1 2 1 1 2 0 0 0", "1 1 0\n0 90\n0\n100 -50\n"))
    w("candela_overflow.ies", ies("1 -1 1e12 2 1 1 2 0 0 0", "1 1 0\n0 90\n0\n100 1e300\n"))
    w("ends_early.ies", ies("1 -1 1 2 2 1 2 0 0 0", "1 1 0\n0 90\n0 90\n100 50 40\n"))
    w("trailing_numbers.ies", ies("1 -1 1 2 1 1 2 0 0 0", "1 1 0\n0 90\n0\n100 50\n7 7 7\n"))
    w("token_too_long.ies", ies("1 -1 1 2 1 1 2 0 0 0", "1 1 0\n0 90\n0\n100 " + "9" * 100 + "\n"))


# --- EULUMDAT: one field per line -----------------------------------------------------------
def make_ldt():
    lines = seed("ldt", "sample.ldt").decode("latin-1").split("\n")
    w = lambda n, d: write("ldt", n, d)

    def edit(name, line_no, value):  # EULUMDAT line numbers start at 1
        l = list(lines)
        l[line_no - 1] = value
        w(name, "\n".join(l))

    w("empty.ldt", "")
    w("truncated_in_header.ldt", "\n".join(lines[:12]))
    w("truncated_in_intensities.ldt", "\n".join(lines[:-20]))
    edit("ityp_7.ldt", 2, "7")
    edit("isym_5.ldt", 3, "5")
    edit("mc_zero.ldt", 4, "0")
    edit("mc_3601.ldt", 4, "3601")
    edit("ng_fraction.ldt", 6, "12.5")
    edit("mc_not_a_number.ldt", 4, "eight")
    edit("lamp_sets_21.ldt", 26, "21")
    # Symmetry 4 (a quadrant) needs a multiple of 4 C-planes; this file has 8, then 6.
    l = list(lines)
    l[2], l[3] = "4", "6"
    w("isym4_mc_6.ldt", "\n".join(l))
    # The first intensity (after the gamma angles) made negative, then not a number.
    n = len(lines)
    # Intensities are the file's last Mc_stored x Ng lines; the seed's last line is empty.
    last = n - 1 if lines[-1] == "" else n
    edit("negative_intensity.ldt", last, "-5")
    edit("intensity_not_a_number.ldt", last, "1,2,3")


# --- TM-25 ray files: binary header, flags, descriptions, rays -------------------------------
def make_tm25():
    base = bytearray(seed("tm25", "sample_64rays.tm25ray"))
    w = lambda n, d: write("tm25", n, bytes(d))

    def patch(name, offset, fmt, value):
        b = bytearray(base)
        struct.pack_into("<" + fmt, b, offset, value)
        w(name, b)

    w("empty.tm25ray", b"")
    w("short_header.tm25ray", base[:100])
    w("in_descriptions.tm25ray", base[:1000])
    patch("wrong_magic.tm25ray", 0, "4s", b"TM26")
    patch("version_2012.tm25ray", 4, "i", 2012)
    # The issue's reproducer: n_rays x items x 4 wraps modulo 2^64 into a small number.
    patch("ray_count_wraps.tm25ray", 20, "Q", (1 << 64) // 28 + 1)
    patch("ray_count_past_eof.tm25ray", 20, "Q", 65)
    patch("ray_count_zero.tm25ray", 20, "Q", 0)
    patch("spectra_negative.tm25ray", 76, "i", -1)
    patch("additional_items_huge.tm25ray", 80, "i", 1 << 30)
    patch("text_bytes_odd.tm25ray", 84, "i", 33)
    patch("position_flag_0.tm25ray", 256, "i", 0)
    patch("radiant_flag_2.tm25ray", 256 + 8, "i", 2)
    patch("no_flux_column.tm25ray", 256 + 8, "i", 0)
    data = 256 + 32 + 9 * 1000 * 4
    patch("nan_position.tm25ray", data + 28 * 5, "f", float("nan"))
    patch("negative_flux.tm25ray", data + 28 * 7 + 24, "f", -1.0)
    patch("inf_flux.tm25ray", data + 24, "f", float("inf"))


# --- Acquisition manifests (JSON) ------------------------------------------------------------
def make_manifest():
    base = json.loads(seed("manifest", "two_images.json"))
    w = lambda n, d: write("manifest", n, d if isinstance(d, (str, bytes)) else json.dumps(d, indent=1))

    def edit(name, fn):
        m = json.loads(json.dumps(base))
        fn(m)
        w(name, m)

    w("empty.json", "")
    w("not_json.json", "{\"version\": 1, \"geometry\": ")
    w("array_not_object.json", "[1, 2, 3]")
    # Nesting: 10^6 levels overflowed the stack once; 65 is already refused.
    w("nested_65_levels.json", "[" * 65 + "]" * 65)
    edit("version_2.json", lambda m: m.update(version=2))
    edit("version_string.json", lambda m: m.update(version="1"))
    edit("missing_geometry.json", lambda m: m.pop("geometry"))
    edit("configuration_spherical.json", lambda m: m["geometry"].update(configuration="spherical"))
    edit("screen_z_1e308.json", lambda m: m["geometry"].update(screen_z_m=1e308))
    edit("screen_before_filter.json", lambda m: m["geometry"].update(screen_z_m=0.1))
    edit("filter_degree_12.json", lambda m: m["filter"].update(degree=12))
    edit("filter_spacing_negative.json", lambda m: m["filter"].update(spacing_m=[-0.0455, 0.0455]))
    edit("filter_grid_zero.json", lambda m: m["filter"].update(grid=[0, 1]))
    edit("filter_grid_huge.json", lambda m: m["filter"].update(grid=[70000, 1]))
    edit("pixels_huge.json", lambda m: m["screen"].update(pixels=[100000, 200]))
    edit("pixels_65536_squared.json", lambda m: m["screen"].update(pixels=[65536, 65536]))
    edit("coefficients_over_2_31.json", lambda m: m["reconstruction"].update(spacing_m=[1e-6, 1e-6]))
    edit("image_index_outside_grid.json", lambda m: m["images"][1].update(index=[5, 0]))
    edit("image_file_missing_key.json", lambda m: m["images"][0].pop("file"))
    edit("exposure_zero.json", lambda m: m["images"][0].update(exposure_s=0))
    edit("units_unknown.json", lambda m: m["units"].update(quantity="candela"))
    # Found by fuzz_manifest_reader: numbers past an int converted to one (undefined behaviour).
    edit("filter_degree_2e23.json", lambda m: m["filter"].update(degree=2e23))
    edit("filter_grid_2e77.json", lambda m: m["filter"].update(grid=[2.22222e77, 1]))


# --- glTF scenes (JSON glTF with data URIs, and binary GLB) -----------------------------------
def gltf(accessors, views=None, buffers=None, meshes=None, materials=None, nodes=None):
    positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    uri = "data:application/octet-stream;base64," + __import__("base64").b64encode(positions).decode()
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "scene": 0,
        "nodes": nodes if nodes is not None else [{"mesh": 0}],
        "meshes": meshes if meshes is not None else [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": buffers if buffers is not None else [{"byteLength": 36, "uri": uri}],
        "bufferViews": views if views is not None else [{"buffer": 0, "byteLength": 36}],
        "accessors": accessors,
    }
    if materials is not None:
        doc["materials"] = materials
    return json.dumps(doc, indent=1)


def make_gltf():
    w = lambda n, d: write("gltf", n, d)
    pos = {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
           "min": [0, 0, 0], "max": [1, 1, 0]}
    w("empty.gltf", "")
    w("not_json.gltf", "{\"asset\": {\"version\": \"2.0\"}, ")
    # The issue's reproducers: counts and offsets near 2^64 wrapped the bound checks.
    w("accessor_count_2_64.gltf", gltf([dict(pos, count=18446744073709551615)]))
    w("view_offset_2_64.gltf", gltf([pos], views=[{"buffer": 0, "byteLength": 36, "byteOffset": 18446744073709551600}]))
    w("accessor_past_view.gltf", gltf([dict(pos, count=4)]))
    w("mat4_positions.gltf", gltf([dict(pos, type="MAT4", count=1)],
                                  views=[{"buffer": 0, "byteLength": 36}]))
    w("indices_mat4.gltf", gltf([pos, dict(pos, type="MAT4", count=1)],
                                meshes=[{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}]))
    # Found by fuzz_gltf_scene: float indices (-16640 converted to an unsigned index was
    # undefined behaviour), and a buffer-less accessor of 2^64 - 1 zeros.
    neg = struct.pack("<3f", 0, -16640, 1)
    w("indices_float.gltf", gltf([pos, {"bufferView": 1, "componentType": 5126, "count": 3, "type": "SCALAR"}],
                                 views=[{"buffer": 0, "byteLength": 36}, {"buffer": 1, "byteLength": 12}],
                                 buffers=[json.loads(gltf([pos]))["buffers"][0],
                                          {"byteLength": 12, "uri": "data:application/octet-stream;base64," +
                                           __import__("base64").b64encode(neg).decode()}],
                                 meshes=[{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}]))
    w("accessor_without_view_2_64.gltf", gltf([{"componentType": 5126, "count": 18446744073709551615, "type": "VEC3"}]))
    w("material_past_end.gltf", gltf([pos], meshes=[{"primitives": [{"attributes": {"POSITION": 0}, "material": 7}]}]))
    w("mesh_past_end.gltf", gltf([pos], nodes=[{"mesh": 3}]))
    w("node_cycle.gltf", gltf([pos], nodes=[{"mesh": 0, "children": [1]}, {"children": [0]}]))
    w("buffer_past_end.gltf", gltf([pos], views=[{"buffer": 4, "byteLength": 36}]))
    # A buffer that names a device: it would block (a FIFO, /dev/stdin) or never end.
    w("buffer_uri_dev_zero.gltf", gltf([pos], buffers=[{"byteLength": 36, "uri": "/dev/zero"}]))
    w("buffer_uri_missing.gltf", gltf([pos], buffers=[{"byteLength": 36, "uri": "no_such_buffer.bin"}]))
    # GLB: the header's length disagrees with the file.
    body = gltf([pos]).encode()
    body += b" " * (-len(body) % 4)
    glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(body) + 1000) + struct.pack("<I4s", len(body), b"JSON") + body
    w("glb_length_past_eof.glb", glb)
    w("glb_truncated.glb", glb[:20])


if __name__ == "__main__":
    make_ies()
    make_ldt()
    make_tm25()
    make_manifest()
    make_gltf()
