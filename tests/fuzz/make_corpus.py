#!/usr/bin/env python3
"""Seed corpora and dictionaries for the libFuzzer targets (tests/fuzz/fuzz_*.cpp).

  make_corpus.py --root REPO --out DIR [--settings-json FILE] [--assets DIR]

Writes DIR/<target>/ (seed inputs) and DIR/<target>.dict (libFuzzer dictionaries) for scene, capture, settings,
gltf and vdb. Seeds come from scenes/, scenes/captures/, tests/bad_input/, tests/gpu/scenes/ and the shared assets
(../shared/assets, when present). A scene's glTF "file" and medium "vdb" fields and a capture's "scene" field are
pointed at the fixtures the targets write next to each input (box.gltf, grid.vdb, scene.json), so that mutations
reach the referenced loaders. External glTF buffers and images are embedded as data URIs (one input is one file).
The dictionaries are the format's keys, taken from the loaders' sources (every short lower-case string literal), the
settings registry (`manylights settings --json`: keys and enum values) and the glTF 2.0 schema's property names.
The VDB seeds are written by fuzz_vdb itself (ML_FUZZ_WRITE_SEEDS=DIR), since writing a .vdb needs OpenVDB.
Standard library only.
"""
import argparse
import base64
import json
import mimetypes
import pathlib
import re
import sys

GLTF_KEYS = """asset version generator copyright minVersion scene scenes nodes name children mesh matrix translation
rotation scale camera skin weights meshes primitives attributes POSITION NORMAL TEXCOORD_0 TEXCOORD_1 TANGENT COLOR_0
JOINTS_0 WEIGHTS_0 indices material mode targets materials pbrMetallicRoughness baseColorFactor baseColorTexture
metallicFactor roughnessFactor metallicRoughnessTexture normalTexture occlusionTexture emissiveTexture emissiveFactor
alphaMode alphaCutoff doubleSided index texCoord strength textures sampler source images uri mimeType bufferView
samplers magFilter minFilter wrapS wrapT buffers byteLength bufferViews buffer byteOffset byteStride target
accessors componentType normalized count type max min sparse values SCALAR VEC2 VEC3 VEC4 MAT2 MAT3 MAT4 OPAQUE MASK
BLEND extensions extensionsUsed extensionsRequired extras KHR_materials_emissive_strength emissiveStrength
KHR_texture_transform KHR_materials_unlit image/png image/jpeg data:application/octet-stream;base64,
data:image/png;base64,""".split()
GLTF_NUMBERS = ["5120", "5121", "5122", "5123", "5125", "5126", "34962", "34963", "9728", "9729", "10497"]


def dict_line(token):
    return '"' + token.replace("\\", "\\\\").replace('"', '\\"') + '"'


def literals(paths):
    out = set()
    for p in paths:
        out.update(re.findall(r'"([a-z_][a-z0-9_]{1,40})"', p.read_text(encoding="utf-8", errors="replace")))
    return out


def write_dict(path, tokens):
    path.write_text("".join(dict_line(t) + "\n" for t in sorted(set(tokens))), encoding="utf-8")


def retarget(value, key, new):
    """Points every `key` string field of a JSON tree at `new`."""
    if isinstance(value, dict):
        return {k: (new if k == key and isinstance(v, str) else retarget(v, key, new)) for k, v in value.items()}
    if isinstance(value, list):
        return [retarget(v, key, new) for v in value]
    return value


def load_json(path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError):
        return None


def embed_gltf(path):
    """A .gltf whose external buffers and images become data URIs (None when it cannot be read)."""
    doc = load_json(path)
    if not isinstance(doc, dict):
        return None
    for kind in ("buffers", "images"):
        for item in doc.get(kind, []) or []:
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:"):
                f = path.parent / uri
                if not f.is_file() or f.stat().st_size > 4 << 20:
                    continue
                mime = mimetypes.guess_type(f.name)[0] or "application/octet-stream"
                item["uri"] = "data:%s;base64,%s" % (mime, base64.b64encode(f.read_bytes()).decode())
    return json.dumps(doc)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--out", required=True, type=pathlib.Path)
    ap.add_argument("--settings-json", type=pathlib.Path, help="output of `manylights settings --json`")
    ap.add_argument("--assets", type=pathlib.Path, help="the shared assets folder (default ROOT/../shared/assets)")
    a = ap.parse_args()
    root, out = a.root.resolve(), a.out
    assets = a.assets or (root.parent / "shared" / "assets")
    dirs = {t: out / t for t in ("scene", "capture", "settings", "gltf", "vdb")}
    for d in dirs.values():
        d.mkdir(parents=True, exist_ok=True)
    counts = dict.fromkeys(dirs, 0)

    def seed(target, name, data):
        p = dirs[target] / name
        p.write_bytes(data.encode() if isinstance(data, str) else data)
        counts[target] += 1

    # Scenes: as shipped, and retargeted at the fixtures.
    scene_files = sorted((root / "scenes").glob("*.json")) + sorted((root / "tests" / "bad_input").glob("*.json")) \
        + sorted((root / "tests" / "gpu" / "scenes").glob("*.json"))
    for f in scene_files:
        seed("scene", f.parent.name + "_" + f.name, f.read_bytes())
        doc = load_json(f)
        if isinstance(doc, dict):
            doc = retarget(retarget(doc, "file", "box.gltf"), "vdb", "grid.vdb")
            seed("scene", "fixture_" + f.parent.name + "_" + f.name, json.dumps(doc, indent=1))
    # Captures (scripts and golden captures), pointed at the fixture scene.
    capture_files = sorted((root / "scenes" / "captures").glob("*.json")) + \
        sorted((root / "tests" / "golden" / "captures").glob("*.json"))
    for f in capture_files:
        doc = load_json(f)
        if isinstance(doc, dict):
            seed("capture", f.name, json.dumps(retarget(doc, "scene", "scene.json"), indent=1))
    # Settings: the scenes' render blocks and capture settings as objects, and --set lines from the registry.
    settings = []
    if a.settings_json and a.settings_json.is_file():
        settings = json.loads(a.settings_json.read_text())
        settings = settings.get("settings", settings) if isinstance(settings, dict) else settings
    lines = []
    for s in settings:
        key, default = s["key"], s.get("default")
        text = "x".join(str(v) for v in default) if isinstance(default, list) else (
            json.dumps(default) if isinstance(default, bool) else str(default))
        lines.append("%s=%s" % (key, text))
    for i in range(0, len(lines), 8):
        seed("settings", "set_%03d.txt" % (i // 8), "\n".join(lines[i:i + 8]))
    for f in scene_files + capture_files:
        doc = load_json(f)
        if isinstance(doc, dict):
            for block in (doc.get("render"), doc.get("settings")):
                if isinstance(block, dict) and block:
                    seed("settings", "json_" + f.stem + ".json", json.dumps(block))
    # glTF: the shared assets (buffers and images embedded), the broken test file and the fixture's shape.
    if assets.is_dir():
        for f in sorted(assets.rglob("*.glb")):
            seed("gltf", f.parent.name + "_" + f.name, f.read_bytes())
        for f in sorted(assets.rglob("*.gltf")):
            text = embed_gltf(f)
            if text and len(text) <= 1 << 20:
                seed("gltf", f.parent.name + "_" + f.name, text)
        for f in sorted(assets.rglob("*.vdb")):
            if f.stat().st_size <= 1 << 20:
                seed("vdb", f.parent.name + "_" + f.name, f.read_bytes())
    for f in sorted((root / "tests" / "bad_input").glob("*.gltf")):
        seed("gltf", "bad_input_" + f.name, f.read_bytes())

    # Dictionaries.
    sources = [root / "engine" / "scene" / n for n in ("SceneLoader.cpp", "Shapes.cpp", "Scene.h")]
    setting_tokens = set()
    for s in settings:
        setting_tokens.add(s["key"])
        setting_tokens.update(s["key"].split("."))
        setting_tokens.update(str(c) for c in s.get("choices", []) or [])
    setting_tokens.update(["inf", "true", "false", "=", "x", "1e30", "-1", "2147483647"])
    write_dict(out / "scene.dict", literals([p for p in sources if p.is_file()]) | setting_tokens)
    write_dict(out / "capture.dict", literals([root / "app" / "CaptureScript.cpp"]) | setting_tokens |
               {"exr", "png", "stats", "scene.json"})
    write_dict(out / "settings.dict", setting_tokens)
    write_dict(out / "gltf.dict", GLTF_KEYS + GLTF_NUMBERS + ["glTF", "JSON", "BIN"])
    print("make_corpus: " + ", ".join("%s %d seeds" % (t, n) for t, n in counts.items()) + " in " + str(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
