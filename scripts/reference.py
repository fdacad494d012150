#!/usr/bin/env python3
"""Ground-truth renders of a manylights scene with Mitsuba 3 (unbiased path tracing).

    reference.py SCENE.json -o OUT_PREFIX [--size WxH] [--spp N] [--depth direct|onebounce|full|all|LIST]
                 [--seed S] [--chunk N] [--variant V] [--exr-layers both|default|named]
                 [--exe build/app/manylights] [--media-dir DIR]

The scene JSON is parsed here, independently of the C++ loader (that independence is the point: the reference
checks our loader, transforms and units), and the Mitsuba scene is built in memory. glTF files are read by the
small numpy reader below (not Mitsuba's, which has none), including node transforms, base colour factor and
texture, and emissive factor x KHR_materials_emissive_strength.

Depths ("bounces" count surface interactions after the camera ray's first hit):
  direct     emitted radiance seen directly + direct light from every emitter (Mitsuba path, max_depth 2);
             in our layers emission + direct (spot lights) + emitter_direct (emissive surfaces, area emitters here)
  onebounce  + light reflected once more (max_depth 3)
  full       all bounces (max_depth -1, Russian roulette off: rr_depth 1000)
  indirect   full - direct, written whenever both are rendered; both use the same seed per chunk so their
             common noise cancels
  all        direct, onebounce, full (and so indirect)
A comma list (e.g. "direct,full") renders several.

Participating media (the scene's "media"): the integrator is Mitsuba's `volpath` instead of `path`, and the depths
count every scattering event, on a surface or in the medium (volpath's max_depth, rr_depth 1000 as above):
  direct     max_depth 2: emission seen + direct light on surfaces + single scattering in the medium, every path
             attenuated by the medium both ways (camera ray: delta tracking; shadow rays: ratio tracking). In our
             layers: emission + transmittance * direct + media_single (our `direct` is already attenuated toward
             the light, `transmittance` is T_cam; our composite does not attenuate `emission` by T_cam, Mitsuba
             does: the shipped medium scenes have no emissive surface behind the medium).
  onebounce  max_depth 3: + paths with one more scattering event, on a surface or in the medium (no layer of ours
             holds exactly this)
  full       all orders, surfaces and medium: our `combined` (its `indirect` has only surface-to-surface VPL light
             today, so the difference also holds multiple scattering and light scattered between medium and
             surfaces)
  indirect   full - direct, as above
The grid reaches Mitsuba through `manylights media-export SCENE.json -o TMP` (--exe): the renderer's own VDB
loader and box filter (media.max_resolution as the scene's render block sets it), written as Mitsuba .vol grids
(float32, x fastest) with TMP/media.json (`to_world`: the grid's unit cube [0,1]^3 -> world, texel centres at
(i + 0.5) / size, as the renderer's 3D texture and Dr.Jit's trilinear texture both place them). The optical
parameters (sigma_t_scale, albedo, g) are parsed from the scene here and must agree with media.json. --media-dir
DIR uses DIR/media.json and its grids instead of running the exporter (tests, grids made by hand).

Outputs: OUT_PREFIX.<depth>.exr (float32 RGB, ZIP; channels R,G,B and the same as layer "<depth>.R/G/B" so that
`manylights compare ours.exr OUT_PREFIX.direct.exr --layer direct` works) and OUT_PREFIX.json (command line, spp,
seed, size, Mitsuba version, variant, wall time).

Note: FLIP's own EXR reader corrupts rows of EXR files written by Mitsuba: always pass numpy arrays to FLIP
(scripts/metrics.py does).

Exit status: 0 success, 1 runtime failure, 2 bad input (one line naming the file and the JSON path).
"""
from __future__ import annotations

import argparse
import base64
import json
import math
import os
import struct
import sys
import tempfile
import time
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "mitsuba", "drjit", "OpenEXR")

import numpy as np  # noqa: E402

from mltools import DEFAULT_EXE  # noqa: E402
from mltools.errors import EXIT_BAD_INPUT, EXIT_FAILURE, BadInput, Failure  # noqa: E402
from mltools.runner import check_exe, run_exe  # noqa: E402
from mltools.sizes import size_arg  # noqa: E402

DEPTHS = {"direct": 2, "onebounce": 3, "full": -1}
RR_DEPTH = 1000  # no Russian roulette before this many bounces
MAX_MEDIA = 1    # as the renderer (engine/scene/SceneLoader.cpp, kMaxMedia)


class InputError(BadInput):
    """Bad input: reported as 'file: /json/path: message', exit status 2."""

    def __init__(self, file, path, message):
        super().__init__(f"{file}: {path}: {message}" if path else f"{file}: {message}")


# ----------------------------------------------------------------------------------------------------------------
# Strict JSON access (every key must be known; wrong types are errors naming the JSON path)


class Node:
    def __init__(self, value, file, path=""):
        self.value, self.file, self.path = value, file, path

    def fail(self, message):
        raise InputError(self.file, self.path or "/", message)

    def child(self, key):
        return Node(self.value[key], self.file, f"{self.path}/{key}")

    def obj(self):
        if not isinstance(self.value, dict):
            self.fail("expected an object")
        return self

    def allow(self, keys):
        self.obj()
        for k in self.value:
            if k not in keys:
                Node(None, self.file, f"{self.path}/{k}").fail(f"unknown key (expected one of: {', '.join(keys)})")

    def has(self, key):
        return isinstance(self.value, dict) and key in self.value

    def get(self, key, required=True):
        if not self.has(key):
            if required:
                self.fail(f"missing key \"{key}\"")
            return None
        return self.child(key)

    def number(self, lo=-math.inf, hi=math.inf, lo_open=False):
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail("expected a number")
        if v < lo or v > hi or (lo_open and v == lo):
            self.fail(f"{v} out of range ({'(' if lo_open else '['}{lo}, {hi}])")
        return float(v)

    def numbers(self, n, lo=-math.inf, hi=math.inf, lo_open=False):
        if not isinstance(self.value, list) or len(self.value) != n:
            self.fail(f"expected {n} numbers")
        return np.array([self.child(i).number(lo, hi, lo_open) for i in range(n)], dtype=np.float64)

    def string(self):
        if not isinstance(self.value, str):
            self.fail("expected a string")
        return self.value

    def boolean(self):
        if not isinstance(self.value, bool):
            self.fail("expected true or false")
        return self.value

    def integer(self, lo, hi):
        v = self.value
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail("expected an integer")
        if v < lo or v > hi:
            self.fail(f"{v} out of range [{lo}, {hi}]")
        return v


# ----------------------------------------------------------------------------------------------------------------
# Transforms (4x4, column vectors, float64)


def translate(t):
    m = np.eye(4)
    m[:3, 3] = t
    return m


def scale(s):
    return np.diag([s[0], s[1], s[2], 1.0])


def rotate(axis, angle_deg):
    """Right-handed rotation about `axis` (as glm::rotate)."""
    a = np.asarray(axis, np.float64)
    n = np.linalg.norm(a)
    if n == 0:
        raise ValueError("zero rotation axis")
    x, y, z = a / n
    t = math.radians(angle_deg)
    c, s = math.cos(t), math.sin(t)
    C = 1 - c
    m = np.eye(4)
    m[:3, :3] = [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                 [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                 [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]
    return m


def quat_to_matrix(q):
    x, y, z, w = q
    m = np.eye(4)
    m[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return m


# ----------------------------------------------------------------------------------------------------------------
# The scene description (independent of Mitsuba)


class Material:
    def __init__(self, albedo, emission=None, texture=None):
        self.albedo = np.asarray(albedo, np.float64)  # linear RGB
        self.emission = None if emission is None or not np.any(np.asarray(emission) > 0) else np.asarray(emission)
        self.texture = texture  # HxWx3 float32 linear (already multiplied by the factor), or None


class Shape:
    """kind: rectangle | cube | sphere | mesh. to_world (4x4) for the analytic ones; mesh arrays for meshes."""

    def __init__(self, kind, name, material, to_world=None, positions=None, normals=None, uvs=None, faces=None):
        self.kind, self.name, self.material, self.to_world = kind, name, material, to_world
        self.positions, self.normals, self.uvs, self.faces = positions, normals, uvs, faces


class Spot:
    def __init__(self, name, position, direction, intensity, cutoff_deg, beam_deg):
        self.name, self.position, self.direction = name, position, direction
        self.intensity, self.cutoff_deg, self.beam_deg = intensity, cutoff_deg, beam_deg


class MediumSource:
    """A medium of the scene file (what the exporter is asked for, and the optical parameters parsed here)."""

    def __init__(self, name, vdb, grid, sigma_t_scale, albedo, g, path):
        self.name, self.vdb, self.grid, self.path = name, vdb, grid, path
        self.sigma_t_scale, self.albedo, self.g = sigma_t_scale, np.asarray(albedo, np.float64), g


class Scene:
    def __init__(self):
        self.camera = None  # dict position, target, up, fov_y_deg
        self.size = (512, 512)
        self.shapes: list[Shape] = []
        self.spots: list[Spot] = []
        self.media: list[MediumSource] = []


def parse_transform(node: Node):
    node.allow(["translate", "rotate_deg", "scale"])
    m = np.eye(4)
    t = node.get("translate", False)
    if t is not None:
        m = m @ translate(t.numbers(3))
    r = node.get("rotate_deg", False)
    if r is not None:
        v = r.numbers(4)
        if np.linalg.norm(v[:3]) == 0:
            r.fail("rotation axis is zero")
        m = m @ rotate(v[:3], v[3])
    s = node.get("scale", False)
    sv = np.ones(3)
    if s is not None:
        if isinstance(s.value, list):
            sv = s.numbers(3, 0, math.inf, lo_open=True)
        else:
            sv = np.full(3, s.number(0, math.inf, lo_open=True))
        m = m @ scale(sv)
    return m, sv


def parse_material(node: Node):
    node.allow(["albedo", "emission"])
    albedo = node.get("albedo").numbers(3, 0, 1)
    e = node.get("emission", False)
    return Material(albedo, e.numbers(3, 0) if e is not None else None)


def parse_scene(path: Path) -> Scene:
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(path, "", "file not found")
    except json.JSONDecodeError as e:
        raise InputError(path, "", f"invalid JSON: {e}")
    root = Node(doc, path)
    root.allow(["version", "camera", "materials", "objects", "lights", "media", "render"])
    if root.get("version").integer(1, 1) != 1:
        root.fail("unsupported version")
    scene = Scene()

    cam = root.get("camera")
    cam.allow(["position", "target", "up", "fov_y_deg"])
    scene.camera = {"position": cam.get("position").numbers(3), "target": cam.get("target").numbers(3),
                    "up": cam.get("up").numbers(3), "fov_y_deg": cam.get("fov_y_deg").number(0, 180, True)}

    materials = {}
    if root.has("materials"):
        mats = root.get("materials").obj()
        for name in mats.value:
            materials[name] = parse_material(mats.child(name))

    if root.has("render"):
        render = root.get("render").obj()
        # Only render.size matters to the reference; technique settings (direct.*, light_shadow.*, ...) are ours.
        size_node = None
        for k in render.value:
            if k in ("size", "render.size"):
                size_node = render.child(k)
        if size_node is not None:
            w, h = size_node.numbers(2, 1, 16384)
            scene.size = (int(w), int(h))

    objects = root.get("objects", False)
    if objects is not None:
        if not isinstance(objects.value, list):
            objects.fail("expected an array")
        for i in range(len(objects.value)):
            parse_object(objects.child(i), materials, scene, path)

    lights = root.get("lights", False)
    if lights is not None:
        if not isinstance(lights.value, list):
            lights.fail("expected an array")
        if len(lights.value) > 8:
            lights.fail("at most 8 lights")
        for i in range(len(lights.value)):
            ln = lights.child(i)
            ln.allow(["type", "name", "position", "direction", "target", "intensity", "cutoff_angle_deg",
                      "beam_width_deg"])
            if ln.get("type").string() != "spot":
                ln.child("type").fail("unknown light type (expected \"spot\")")
            pos = ln.get("position").numbers(3)
            if ln.has("direction") == ln.has("target"):
                ln.fail("give exactly one of \"direction\" and \"target\"")
            d = ln.get("direction").numbers(3) if ln.has("direction") else ln.get("target").numbers(3) - pos
            if np.linalg.norm(d) == 0:
                ln.fail("zero direction")
            cutoff = ln.get("cutoff_angle_deg").number(0, 85, lo_open=True)
            beam = ln.get("beam_width_deg").number(0, cutoff)
            name = ln.get("name").string() if ln.has("name") else f"light{i}"
            scene.spots.append(Spot(name, pos, d / np.linalg.norm(d), ln.get("intensity").numbers(3, 0), cutoff,
                                    beam))

    media = root.get("media", False)
    if media is not None:
        if not isinstance(media.value, list):
            media.fail("expected an array")
        if len(media.value) > MAX_MEDIA:
            media.fail(f"at most {MAX_MEDIA} medium is supported (as the renderer), got {len(media.value)}")
        for i in range(len(media.value)):
            scene.media.append(parse_medium(media.child(i), i, path))
    return scene


def parse_medium(mn: Node, index, scene_file: Path) -> MediumSource:
    """A medium's optical parameters, with the renderer's defaults and ranges (engine/scene/SceneLoader.cpp). Its
    grid and transform reach us through the exporter (media.json), not from here."""
    mn.allow(["name", "vdb", "grid", "transform", "sigma_t_scale", "albedo", "g", "convert"])
    name = mn.get("name").string() if mn.has("name") else f"media/{index}"
    vdb = (scene_file.parent / mn.get("vdb").string()).resolve()
    grid = mn.get("grid").string() if mn.has("grid") else "density"
    if mn.has("convert") and mn.get("convert").string() not in ("none", "sdf_to_fog"):
        mn.child("convert").fail("expected \"none\" or \"sdf_to_fog\"")
    if mn.has("transform"):
        parse_transform(mn.get("transform"))  # checked here; the exporter's to_world includes it
    sigma_t_scale = mn.get("sigma_t_scale").number(0) if mn.has("sigma_t_scale") else 1.0
    albedo = mn.get("albedo").numbers(3, 0, 1) if mn.has("albedo") else np.full(3, 0.8)
    g = mn.get("g").number(-1, 1) if mn.has("g") else 0.0
    if abs(g) >= 1:
        mn.child("g").fail(f"g (Henyey-Greenstein anisotropy) must be in (-1, 1), got {g}")
    return MediumSource(name, vdb, grid, sigma_t_scale, albedo, g, mn.path)


def parse_object(on: Node, materials, scene: Scene, scene_file: Path):
    on.obj()
    kind = on.get("type").string()
    common = ["type", "name", "material", "transform"]
    extra = {"quad": ["size"], "box": ["size"], "sphere": ["radius", "subdivisions", "inward"], "gltf": ["file"]}
    if kind not in extra:
        on.child("type").fail(f"unknown object type \"{kind}\" (expected quad, box, sphere or gltf)")
    on.allow(common + extra[kind])
    name = on.get("name").string() if on.has("name") else on.path
    m, sv = (parse_transform(on.get("transform")) if on.has("transform") else (np.eye(4), np.ones(3)))
    mat = None
    if on.has("material"):
        mn = on.get("material")
        mname = mn.string()
        if mname not in materials:
            mn.fail(f"unknown material \"{mname}\"")
        mat = materials[mname]
    elif kind != "gltf":
        on.fail("missing key \"material\"")

    if kind == "quad":
        w, h = on.get("size").numbers(2, 0, math.inf, lo_open=True)
        scene.shapes.append(Shape("rectangle", name, mat, m @ scale([w / 2, h / 2, 1])))
    elif kind == "box":
        s = on.get("size").numbers(3, 0, math.inf, lo_open=True)
        scene.shapes.append(Shape("cube", name, mat, m @ scale(s / 2)))
    elif kind == "sphere":
        r = on.get("radius").number(0, math.inf, lo_open=True)
        subdiv = on.get("subdivisions").integer(0, 7) if on.has("subdivisions") else 4
        if on.has("inward"):
            on.get("inward").boolean()  # normals only: irrelevant for two-sided diffuse
        if np.allclose(sv, sv[0]):
            scene.shapes.append(Shape("sphere", name, mat, m @ scale([r, r, r])))
        else:  # Mitsuba's sphere allows no non-uniform scale: an icosphere mesh (finer than ours) instead
            p, f = icosphere(max(subdiv, 6))
            pw = (m @ np.c_[p * r, np.ones(len(p))].T).T[:, :3]
            nw = (np.linalg.inv(m[:3, :3]).T @ p.T).T
            scene.shapes.append(Shape("mesh", name, mat, positions=pw, normals=nw, faces=f))
    else:
        f = on.get("file")
        gltf_path = (scene_file.parent / f.string()).resolve()
        if not gltf_path.exists():
            f.fail(f"file not found: {gltf_path}")
        try:
            shapes = read_gltf(gltf_path, m, mat)
        except InputError:
            raise
        except (KeyError, TypeError, ValueError, IndexError, struct.error) as e:
            raise InputError(gltf_path, "", f"malformed glTF ({type(e).__name__}: {e})")
        scene.shapes.extend(shapes)


def icosphere(levels):
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
         [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6],
         [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
         [8, 6, 7], [9, 8, 1]]
    v = [np.array(p, np.float64) / np.linalg.norm(p) for p in v]
    for _ in range(levels):
        cache, nf = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                p = v[a] + v[b]
                v.append(p / np.linalg.norm(p))
                cache[key] = len(v) - 1
            return cache[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = nf
    return np.array(v), np.array(f, np.uint32)


# ----------------------------------------------------------------------------------------------------------------
# A small glTF 2.0 reader (numpy)

_COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


class Gltf:
    def __init__(self, path: Path):
        self.path = path
        data = path.read_bytes()
        self.bin = None
        if data[:4] == b"glTF":
            _, _, length = struct.unpack_from("<III", data, 0)
            off, doc = 12, None
            while off < min(length, len(data)):
                clen, ctype = struct.unpack_from("<II", data, off)
                chunk = data[off + 8: off + 8 + clen]
                if ctype == 0x4E4F534A:  # JSON
                    doc = json.loads(chunk.decode("utf-8"))
                elif ctype == 0x004E4942:  # BIN
                    self.bin = chunk
                off += 8 + clen
            if doc is None:
                self.fail("", "GLB without a JSON chunk")
            self.doc = doc
        else:
            try:
                self.doc = json.loads(data.decode("utf-8"))
            except (UnicodeDecodeError, json.JSONDecodeError) as e:
                self.fail("", f"invalid glTF JSON: {e}")
        self._buffers = {}

    def fail(self, jpath, message):
        raise InputError(self.path, jpath, message)

    def item(self, kind, index):
        arr = self.doc.get(kind, [])
        if not isinstance(index, int) or index < 0 or index >= len(arr):
            self.fail(f"/{kind}/{index}", "index out of range")
        return arr[index]

    def uri_bytes(self, uri, jpath):
        if uri.startswith("data:"):
            return base64.b64decode(uri.split(",", 1)[1])
        from urllib.parse import unquote
        p = self.path.parent / unquote(uri)
        if not p.exists():
            self.fail(jpath, f"file not found: {p}")
        return p.read_bytes()

    def buffer(self, index):
        if index not in self._buffers:
            b = self.item("buffers", index)
            if "uri" in b:
                self._buffers[index] = self.uri_bytes(b["uri"], f"/buffers/{index}/uri")
            elif self.bin is not None and index == 0:
                self._buffers[index] = self.bin
            else:
                self.fail(f"/buffers/{index}", "buffer without uri and no GLB BIN chunk")
        return self._buffers[index]

    def buffer_view_bytes(self, index):
        bv = self.item("bufferViews", index)
        data = self.buffer(bv["buffer"])
        off = bv.get("byteOffset", 0)
        return data[off: off + bv["byteLength"]], bv.get("byteStride")

    def accessor(self, index):
        """Returns an (count, ncomp) float64 or integer array."""
        a = self.item("accessors", index)
        jpath = f"/accessors/{index}"
        if "sparse" in a:
            self.fail(jpath + "/sparse", "sparse accessors are not supported by the reference exporter")
        dtype = np.dtype(_COMPONENT[a["componentType"]]).newbyteorder("<")
        n = _NCOMP[a["type"]]
        count = a["count"]
        if "bufferView" not in a:
            out = np.zeros((count, n), dtype)
        else:
            data, stride = self.buffer_view_bytes(a["bufferView"])
            off = a.get("byteOffset", 0)
            elem = dtype.itemsize * n
            stride = stride or elem
            if off + stride * (count - 1) + elem > len(data):
                self.fail(jpath, "accessor runs past its buffer view")
            raw = np.frombuffer(data, np.uint8, count=stride * (count - 1) + elem if count else 0, offset=off)
            if count:
                rows = np.lib.stride_tricks.as_strided(raw, shape=(count, elem), strides=(stride, 1))
                out = np.ascontiguousarray(rows).view(dtype).reshape(count, n)
            else:
                out = np.zeros((0, n), dtype)
        if a.get("normalized", False):
            info = np.iinfo(dtype)
            return np.maximum(out.astype(np.float64) / info.max, -1.0)
        return out

    def node_matrix(self, node):
        if "matrix" in node:
            return np.array(node["matrix"], np.float64).reshape(4, 4).T  # column-major
        m = np.eye(4)
        if "translation" in node:
            m = m @ translate(node["translation"])
        if "rotation" in node:
            m = m @ quat_to_matrix(node["rotation"])
        if "scale" in node:
            m = m @ scale(node["scale"])
        return m


def read_gltf(path: Path, object_matrix, override: Material | None):
    g = Gltf(path)
    doc = g.doc
    materials_cache = {}

    def material(index):
        if override is not None:
            return override
        if index is None:
            return Material([1, 1, 1])
        if index in materials_cache:
            return materials_cache[index]
        gm = g.item("materials", index)
        pbr = gm.get("pbrMetallicRoughness", {})
        factor = np.array(pbr.get("baseColorFactor", [1, 1, 1, 1]), np.float64)[:3]
        emission = np.array(gm.get("emissiveFactor", [0, 0, 0]), np.float64)
        strength = gm.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
        emission = emission * float(strength)
        texture = None
        if "baseColorTexture" in pbr:
            ti = pbr["baseColorTexture"]
            tex = g.item("textures", ti["index"])
            if "source" in tex:
                img = g.item("images", tex["source"])
                if "uri" in img:
                    blob = g.uri_bytes(img["uri"], f"/images/{tex['source']}/uri")
                else:
                    blob, _ = g.buffer_view_bytes(img["bufferView"])
                texture = decode_srgb_image(blob) * factor.astype(np.float32)
        m = Material(factor, emission, texture)
        materials_cache[index] = m
        return m

    shapes = []

    def visit(ni, parent, depth):
        if depth > 64:
            g.fail(f"/nodes/{ni}", "node hierarchy too deep (a cycle?)")
        node = g.item("nodes", ni)
        world = parent @ g.node_matrix(node)
        if "mesh" in node:
            mesh = g.item("meshes", node["mesh"])
            for pi, prim in enumerate(mesh.get("primitives", [])):
                jp = f"/meshes/{node['mesh']}/primitives/{pi}"
                if prim.get("mode", 4) != 4:
                    print(f"warning: {path}: {jp}: skipping a primitive that is not triangles", file=sys.stderr)
                    continue
                attrs = prim["attributes"]
                if "POSITION" not in attrs:
                    g.fail(jp, "primitive without POSITION")
                pos = g.accessor(attrs["POSITION"]).astype(np.float64)
                nrm = g.accessor(attrs["NORMAL"]).astype(np.float64) if "NORMAL" in attrs else None
                uv = g.accessor(attrs["TEXCOORD_0"]).astype(np.float64) if "TEXCOORD_0" in attrs else None
                if "indices" in prim:
                    idx = g.accessor(prim["indices"]).reshape(-1).astype(np.int64)
                else:
                    idx = np.arange(len(pos), dtype=np.int64)
                idx = idx[: len(idx) // 3 * 3]
                if len(idx) and (idx.min() < 0 or idx.max() >= len(pos)):
                    g.fail(jp + "/indices", "index out of range")
                mat = material(prim.get("material"))
                if mat.texture is None:
                    uv = None
                pw = (world @ np.c_[pos, np.ones(len(pos))].T).T[:, :3]
                nw = None
                if nrm is not None:
                    nw = (np.linalg.inv(world[:3, :3]).T @ nrm.T).T
                    ln = np.linalg.norm(nw, axis=1, keepdims=True)
                    nw = nw / np.where(ln > 0, ln, 1)
                shapes.append(Shape("mesh", f"{mesh.get('name', 'mesh')}_{ni}_{pi}", mat, positions=pw,
                                    normals=nw, uvs=uv, faces=idx.reshape(-1, 3).astype(np.uint32)))
        for c in node.get("children", []):
            visit(c, world, depth + 1)

    if "scenes" in doc and doc["scenes"]:
        roots = g.item("scenes", doc.get("scene", 0)).get("nodes", [])
    else:
        children = {c for n in doc.get("nodes", []) for c in n.get("children", [])}
        roots = [i for i in range(len(doc.get("nodes", []))) if i not in children]
    for r in roots:
        visit(r, object_matrix, 0)
    return shapes


def decode_srgb_image(blob: bytes) -> np.ndarray:
    """PNG/JPEG bytes -> HxWx3 float32 linear RGB (sRGB decoded); row 0 = image top (glTF uv v=0)."""
    import mitsuba as mi
    with tempfile.NamedTemporaryFile(suffix=".img", delete=False) as f:
        f.write(blob)
        name = f.name
    try:
        bmp = mi.Bitmap(name)
    finally:
        os.unlink(name)
    bmp = bmp.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False)
    return np.array(bmp, dtype=np.float32).reshape(bmp.height(), bmp.width(), 3)


# ----------------------------------------------------------------------------------------------------------------
# Media: the renderer's grids (manylights media-export) as Mitsuba heterogeneous media

VOL_HEADER = struct.Struct("<3sBi3ii6f")  # "VOL", version 3, encoding 1 (float32), x y z cells, channels, bbox


class MediumGrid:
    """A medium as the exporter wrote it: the .vol grid, `to_world` (4x4: the grid's unit cube [0,1]^3 -> world),
    its size in texels and the optical parameters it was exported with."""

    def __init__(self, name, vol: Path, to_world, size, sigma_t_scale, albedo, g, max_density=None):
        self.name, self.vol, self.to_world, self.size = name, Path(vol), np.asarray(to_world, np.float64), size
        self.sigma_t_scale, self.albedo, self.g = float(sigma_t_scale), np.asarray(albedo, np.float64), float(g)
        self.max_density = max_density


def read_vol_header(path: Path) -> dict:
    """The header of a Mitsuba 3 grid volume (.vol); errors name the file."""
    with open(path, "rb") as f:
        head = f.read(VOL_HEADER.size)
    if len(head) < VOL_HEADER.size:
        raise Failure(f"{path}: not a .vol file (shorter than its {VOL_HEADER.size}-byte header)")
    magic, version, encoding, x, y, z, channels, *bbox = VOL_HEADER.unpack(head)
    if magic != b"VOL" or version != 3 or encoding != 1:
        raise Failure(f"{path}: not a float32 VOL v3 file (magic {magic!r}, version {version}, encoding {encoding})")
    return {"size": [x, y, z], "channels": channels, "bbox": bbox}


def write_vol(path: Path, values: np.ndarray, bbox=(0.0, 0.0, 0.0, 1.0, 1.0, 1.0)):
    """values indexed [z, y, x] (x fastest in memory, as the format), one channel, float32: for tests and hand-made
    grids (the renderer writes its own with media-export)."""
    v = np.ascontiguousarray(values, np.float32)
    if v.ndim != 3:
        raise ValueError("values must be a [z, y, x] array")
    nz, ny, nx = v.shape
    with open(path, "wb") as f:
        f.write(VOL_HEADER.pack(b"VOL", 3, 1, nx, ny, nz, 1, *[float(b) for b in bbox]))
        f.write(v.tobytes())


def read_vol(path: Path) -> np.ndarray:
    """A one-channel .vol as a [z, y, x] float32 array."""
    h = read_vol_header(path)
    x, y, z = h["size"]
    data = np.fromfile(path, np.float32, offset=VOL_HEADER.size)
    if h["channels"] != 1 or data.size != x * y * z:
        raise Failure(f"{path}: {data.size} values for {x}x{y}x{z} cells and {h['channels']} channel(s)")
    return data.reshape(z, y, x)


def export_media(scene_file: Path, exe, out_dir: Path):
    """Runs `manylights media-export SCENE -o OUT_DIR` (the renderer's loader and box filter)."""
    run_exe(check_exe(exe), ["media-export", scene_file, "-o", out_dir], "manylights media-export", echo=False,
            pass_stderr=False)


def load_media(media_dir: Path, scene: Scene | None = None) -> list[MediumGrid]:
    """DIR/media.json and its grids, checked (the header against `size`, a 4x4 affine invertible `to_world`). With
    the scene, the media must be the scene's (count, names) and their optical parameters the ones parsed here."""
    index_file = Path(media_dir) / "media.json"
    try:
        doc = json.loads(index_file.read_text())
    except (OSError, ValueError) as e:
        raise Failure(f"{index_file}: {e}") from None
    out = []
    for i, e in enumerate(doc.get("media", [])):
        where = f"{index_file}: /media/{i}"
        try:
            m = np.array(e["to_world"], np.float64)
            if m.shape != (4, 4) or not np.all(np.isfinite(m)) or not np.allclose(m[3], [0, 0, 0, 1]):
                raise Failure(f"{where}/to_world: expected an affine 4x4 matrix (rows), got {e['to_world']}")
            if abs(np.linalg.det(m[:3, :3])) < 1e-30:
                raise Failure(f"{where}/to_world: singular")
            vol = Path(media_dir) / e["vol"]
            grid = MediumGrid(e.get("name", f"media/{i}"), vol, m, [int(v) for v in e["size"]], e["sigma_t_scale"],
                              e["albedo"], e["g"], e.get("max_density"))
        except (KeyError, TypeError, ValueError) as ex:
            raise Failure(f"{where}: malformed entry ({type(ex).__name__}: {ex})") from None
        if not vol.is_file():
            raise Failure(f"{where}/vol: {vol} not found")
        h = read_vol_header(vol)
        if h["size"] != grid.size or h["channels"] != 1:
            raise Failure(f"{vol}: header {h['size']} x {h['channels']} channel(s) differs from media.json's size "
                          f"{grid.size} (one channel)")
        if vol.stat().st_size != VOL_HEADER.size + 4 * int(np.prod(grid.size)):
            raise Failure(f"{vol}: {vol.stat().st_size} bytes, not a {grid.size} float32 grid")
        check_grid_border(grid)
        out.append(grid)
    if scene is not None:
        if len(out) != len(scene.media):
            raise Failure(f"{index_file}: {len(out)} media, the scene has {len(scene.media)}")
        for grid, src in zip(out, scene.media):
            same = (math.isclose(grid.sigma_t_scale, src.sigma_t_scale, rel_tol=1e-6, abs_tol=1e-12)
                    and np.allclose(grid.albedo, src.albedo, rtol=1e-6, atol=1e-7)
                    and math.isclose(grid.g, src.g, rel_tol=1e-6, abs_tol=1e-7))
            if grid.name != src.name or not same:
                raise Failure(f"{index_file}: medium {grid.name!r} (sigma_t_scale {grid.sigma_t_scale}, albedo "
                              f"{grid.albedo.tolist()}, g {grid.g}) is not the scene's {src.path} {src.name!r} "
                              f"({src.sigma_t_scale}, {src.albedo.tolist()}, {src.g})")
            # The scene's own numbers (parsed here, independently of the C++ loader) go to Mitsuba.
            grid.sigma_t_scale, grid.albedo, grid.g = src.sigma_t_scale, src.albedo, src.g
    return out


def check_grid_border(grid: MediumGrid):
    """Mitsuba's heterogeneous medium samples inside the world-axis-aligned box of the grid's transformed unit cube,
    and gridvolume clamps lookups outside [0,1]^3 to the edge texels; the renderer has no medium outside the unit
    cube. Both agree when to_world is axis-aligned (the box is the cube) or when the grid's faces are zero (the
    exporter pads every grid with a zero texel on each side); otherwise the edge values would spread over the
    box's corners."""
    m = grid.to_world[:3, :3]
    if np.allclose(m, np.diag(np.diag(m)), rtol=0, atol=1e-9 * np.abs(m).max()):
        return
    v = read_vol(grid.vol)
    faces = [v[0], v[-1], v[:, 0], v[:, -1], v[:, :, 0], v[:, :, -1]]
    if any(np.any(f != 0) for f in faces):
        raise Failure(f"{grid.vol}: a rotated grid needs zero texels on its faces (Mitsuba would spread the edge "
                      "values over the corners of its world-aligned box)")


def medium_dict(grid: MediumGrid) -> dict:
    """Mitsuba 3's `heterogeneous` medium of one grid: sigma_t = sigma_t_scale * gridvolume (trilinear, clamped at
    the edges, as the renderer's GL_CLAMP_TO_EDGE texture; outside the grid see check_grid_border), albedo
    constant, HG phase g (Mitsuba's eval takes cos between the two directions pointing away from the scattering
    point, wi toward the camera and wo toward the light, with + 2g cos in the denominator: its g > 0 is forward
    scattering, as ours). The gridvolume's `to_world` maps the unit cube to world (its file's bounding box is
    ignored: use_grid_bbox is false by default) and Dr.Jit's trilinear texture puts texel centres at
    (i + 0.5) / size, as GL: tests/refcheck/test_media_export.py checks all of this."""
    return {
        "type": "heterogeneous",
        "sigma_t": {"type": "gridvolume", "filename": str(grid.vol), "to_world": to_mi_transform(grid.to_world),
                    "filter_type": "trilinear", "wrap_mode": "clamp"},
        "scale": grid.sigma_t_scale,
        "albedo": {"type": "constvolume", "value": {"type": "rgb", "value": grid.albedo.tolist()}},
        "phase": {"type": "hg", "g": grid.g},
        "has_spectral_extinction": False,  # grey sigma_t: one free-flight distribution for every channel
        "sample_emitters": True,
    }


# ----------------------------------------------------------------------------------------------------------------
# Mitsuba scene


def choose_variant(requested=None):
    import mitsuba as mi
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        for cand in ("/usr/lib/x86_64-linux-gnu/libLLVM-19.so", "/usr/lib/llvm-19/lib/libLLVM-19.so",
                     "/usr/lib/aarch64-linux-gnu/libLLVM-19.so", "/usr/lib/llvm-19/lib/libLLVM.so.1"):
            if os.path.exists(cand):
                os.environ["DRJIT_LIBLLVM_PATH"] = cand
                break
    order = [requested] if requested else ["llvm_ad_rgb", "scalar_rgb"]
    for v in order:
        try:
            mi.set_variant(v)
            if v.startswith("llvm"):
                import drjit as dr
                _ = dr.llvm.Float([1.0]) + 1.0  # forces the LLVM backend to initialise
                dr.eval(_)
            return v
        except Exception as e:  # noqa: BLE001
            if requested:
                raise
            print(f"warning: Mitsuba variant {v} unavailable ({e}); falling back to scalar_rgb (slow). "
                  f"Install Debian's libllvm19 and set DRJIT_LIBLLVM_PATH.", file=sys.stderr)
    raise RuntimeError("no Mitsuba variant could be loaded")


def to_mi_transform(m):
    import mitsuba as mi
    return mi.ScalarTransform4f(np.asarray(m, np.float64).tolist())


def bsdf_dict(mat: Material):
    import mitsuba as mi
    if mat.texture is not None:
        refl = {"type": "bitmap", "bitmap": mi.Bitmap(np.ascontiguousarray(mat.texture, np.float32)), "raw": True,
                "filter_type": "bilinear", "wrap_mode": "repeat"}
    else:
        refl = {"type": "rgb", "value": mat.albedo.tolist()}
    return {"type": "twosided", "material": {"type": "diffuse", "reflectance": refl}}


def integrator_dict(depth_name: str, has_media: bool) -> dict:
    """Mitsuba's `path` for surfaces only, `volpath` with media. volpath counts depth at every real scattering event,
    on a surface or in the medium (null collisions and null BSDFs do not count), so max_depth 2 ends every path
    after its first scattering event, having taken next-event estimation there: at a surface (depth 0 -> NEE since
    depth + 1 < 2) that is the direct light, at a medium collision (depth 1 < 2 -> NEE) single scattering, the shadow
    ray's transmittance estimated through the medium in both cases and the camera ray's by delta tracking; the
    phase-sampled continuation hits only area emitters (MIS), none in the medium scenes. That is
    emission + T_cam direct + media_single in our layers."""
    return {"type": "volpath" if has_media else "path", "max_depth": DEPTHS[depth_name], "rr_depth": RR_DEPTH,
            "hide_emitters": False}


def build_mitsuba_scene(scene: Scene, size, spp_per_pass, media: list[MediumGrid] | None = None):
    import mitsuba as mi
    w, h = size
    c = scene.camera
    d = {"type": "scene"}
    d["sensor"] = {
        "type": "perspective", "fov_axis": "y", "fov": c["fov_y_deg"],
        "to_world": mi.ScalarTransform4f().look_at(origin=c["position"].tolist(), target=c["target"].tolist(),
                                                   up=c["up"].tolist()),
        "film": {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": "box"}, "pixel_format": "rgb",
                 "component_format": "float32"},
        "sampler": {"type": "independent", "sample_count": spp_per_pass},
    }
    d["integrator"] = integrator_dict("full", bool(media))
    if media:
        if len(media) > MAX_MEDIA:
            raise Failure(f"{len(media)} media: at most {MAX_MEDIA} is supported")
        # The medium fills the whole scene as the camera's medium, and no surface is a medium interface: surfaces
        # keep their BSDFs (no null-BSDF stencil), every camera, scattered and shadow ray stays in it, and it is
        # zero outside its grid's box (Mitsuba's heterogeneous medium samples only inside the box of sigma_t, which
        # is the padded grid). This is exact for a grid inside a closed room (the plume of cornell_smoke) and for a
        # grid overlapping surfaces, where a null-BSDF bounding box would need the surfaces inside it to be
        # interfaces too, and it avoids the box's ray-offset seams. (A camera outside a closed room would be wrong
        # only if the grid reached out of the room to it.)
        d["sensor"]["medium"] = medium_dict(media[0])
    for i, s in enumerate(scene.shapes):
        key = f"shape{i:04d}"
        if s.kind == "mesh":
            d[key] = make_mesh(s, key)
            continue
        sd = {"type": s.kind, "to_world": to_mi_transform(s.to_world), "bsdf": bsdf_dict(s.material)}
        if s.material.emission is not None:
            sd["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": s.material.emission.tolist()}}
        d[key] = sd
    for i, sp in enumerate(scene.spots):
        up = [0.0, 1.0, 0.0] if abs(sp.direction[1]) < 0.9 else [1.0, 0.0, 0.0]
        d[f"spot{i}"] = {
            "type": "spot", "intensity": {"type": "rgb", "value": sp.intensity.tolist()},
            "cutoff_angle": sp.cutoff_deg, "beam_width": sp.beam_deg,
            "to_world": mi.ScalarTransform4f().look_at(origin=sp.position.tolist(),
                                                       target=(sp.position + sp.direction).tolist(), up=up),
        }
    return mi.load_dict(d)


def make_mesh(s: Shape, key):
    import mitsuba as mi
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(bsdf_dict(s.material))
    if s.material.emission is not None:
        props["emitter"] = mi.load_dict({"type": "area",
                                         "radiance": {"type": "rgb", "value": s.material.emission.tolist()}})
    has_n = s.normals is not None
    has_uv = s.uvs is not None
    mesh = mi.Mesh(key, len(s.positions), len(s.faces), props=props, has_vertex_normals=has_n,
                   has_vertex_texcoords=has_uv)
    p = mi.traverse(mesh)

    def put(name, arr, dtype):
        p[name] = type(p[name])(np.ascontiguousarray(arr, dtype).reshape(-1))

    put("vertex_positions", s.positions, np.float32)
    put("faces", s.faces, np.uint32)
    if has_n:
        put("vertex_normals", s.normals, np.float32)
    if has_uv:
        put("vertex_texcoords", s.uvs, np.float32)  # glTF v=0 is the image top, as Mitsuba's bitmap row 0
    p.update()
    return mesh


# ----------------------------------------------------------------------------------------------------------------
# EXR output


def write_exr(path: Path, rgb: np.ndarray, layer: str | None, default_layer=True):
    import OpenEXR
    rgb = np.ascontiguousarray(rgb, np.float32)
    if not np.all(np.isfinite(rgb)):
        raise RuntimeError(f"{path}: refusing to write NaN/Inf")
    channels = {}
    if default_layer:
        channels["RGB"] = rgb
    if layer:
        channels[layer] = rgb.copy()  # written as <layer>.R, <layer>.G, <layer>.B
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    tmp = path.with_name(path.name + ".tmp.exr")
    with OpenEXR.File(header, channels) as f:
        f.write(str(tmp))
    os.replace(tmp, path)


# ----------------------------------------------------------------------------------------------------------------


def progress(done, total, t0, label):
    n = 30
    k = int(n * done / max(total, 1))
    el = time.time() - t0
    eta = el / done * (total - done) if done else 0
    sys.stderr.write(f"\r{label} [{'#' * k}{'.' * (n - k)}] {done}/{total} spp  {el:6.1f} s  eta {eta:6.1f} s ")
    if done >= total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__[__doc__.index("Depths"):__doc__.index("Outputs:")].rstrip())
    ap.add_argument("scene", type=Path)
    ap.add_argument("-o", "--out", required=True, help="output prefix: PREFIX.<depth>.exr and PREFIX.json")
    ap.add_argument("--size", type=size_arg, help="WxH (default: the scene's render.size)")
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--depth", default="direct", help="direct|onebounce|full|all or a comma list")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--chunk", type=int, default=64, help="samples per pixel per pass")
    ap.add_argument("--variant", help="Mitsuba variant (default llvm_ad_rgb, falling back to scalar_rgb)")
    ap.add_argument("--exr-layers", choices=["both", "default", "named"], default="both",
                    help="channels R,G,B and/or <depth>.R,G,B")
    ap.add_argument("--exe", default=str(DEFAULT_EXE),
                    help="the manylights executable whose media-export writes the media's grids (scenes with media)")
    ap.add_argument("--media-dir", type=Path,
                    help="use DIR/media.json and its .vol grids instead of running media-export")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)

    depths = ["direct", "onebounce", "full"] if args.depth == "all" else args.depth.split(",")
    for dname in depths:
        if dname not in DEPTHS:
            ap.error(f"unknown depth {dname!r} (expected direct, onebounce, full, all)")
    if args.spp <= 0 or args.chunk <= 0:
        ap.error("--spp and --chunk must be positive")

    try:
        scene = parse_scene(args.scene)
        if args.media_dir is not None and not scene.media:
            raise BadInput(f"{args.scene}: --media-dir given but the scene has no media")
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT

    t_start = time.time()
    variant = choose_variant(args.variant)
    import mitsuba as mi
    size = args.size or scene.size
    chunks = []
    left = args.spp
    while left > 0:
        chunks.append(min(args.chunk, left))
        left -= chunks[-1]
    media = []
    try:
        with tempfile.TemporaryDirectory(prefix="manylights-media-") as tmp:
            if scene.media:
                media_dir = args.media_dir
                if media_dir is None:
                    media_dir = Path(tmp)
                    export_media(args.scene, args.exe, media_dir)
                media = load_media(media_dir, scene)
            mscene = build_mitsuba_scene(scene, size, args.chunk, media)  # reads the grids: tmp may go afterwards
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Failure as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_FAILURE
    integrators = {dn: mi.load_dict(integrator_dict(dn, bool(media))) for dn in depths}
    acc = {dn: np.zeros((size[1], size[0], 3), np.float64) for dn in depths}
    t0 = time.time()
    done = 0
    for ci, n in enumerate(chunks):
        seed = (args.seed * 1000003 + ci) & 0xFFFFFFFF  # same seed for every depth: common noise cancels
        for dn in depths:
            img = mi.render(mscene, integrator=integrators[dn], spp=n, seed=seed)
            acc[dn] += np.array(img, dtype=np.float64)[..., :3] * n
        done += n
        if not args.quiet:
            progress(done, args.spp, t0, args.out)
    images = {dn: acc[dn] / args.spp for dn in depths}
    if "direct" in images and "full" in images:
        images["indirect"] = images["full"] - images["direct"]
    wall = time.time() - t_start

    prefix = Path(args.out)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    files = {}
    for dn, img in images.items():
        f = prefix.with_name(prefix.name + f".{dn}.exr")
        write_exr(f, img, dn if args.exr_layers != "default" else None, default_layer=args.exr_layers != "named")
        files[dn] = str(f)
    meta = {
        "command": [sys.executable] + sys.argv if argv is None else ["reference.py"] + list(argv),
        "scene": str(args.scene), "size": list(size), "spp": args.spp, "chunk": args.chunk, "seed": args.seed,
        "depths": list(images), "max_depth": {dn: DEPTHS[dn] for dn in depths}, "rr_depth": RR_DEPTH,
        "integrator": "volpath" if media else "path",
        "mitsuba_version": mi.__version__, "variant": variant, "wall_time_s": round(wall, 3),
        "render_time_s": round(time.time() - t0, 3), "files": files,
        "sum": {dn: float(img.sum()) for dn, img in images.items()},
    }
    if media:
        meta["media"] = [{"name": g.name, "size": g.size, "to_world": g.to_world.tolist(),
                          "sigma_t_scale": g.sigma_t_scale, "albedo": g.albedo.tolist(), "g": g.g,
                          "max_density": g.max_density,
                          "grid": "media-export" if args.media_dir is None else str(args.media_dir)} for g in media]
    prefix.with_name(prefix.name + ".json").write_text(json.dumps(meta, indent=2) + "\n")
    if not args.quiet:
        print(f"wrote {', '.join(files.values())} ({wall:.1f} s, {variant})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
