#!/usr/bin/env python3
"""scene.json against its JSON Schema (docs/scene.schema.json), and what the schema cannot say.

usage: check_scene_schema.py PATCHWORK_BINARY SCHEMA OUT_DIR

Exports a small region as OBJ + scene.json and checks that
  - the file validates against the schema (JSON Schema 2020-12, python3-jsonschema);
  - documents the schema must refuse are refused (so the check can fail): a rotation in the
    old [w, x, y, z] layout of 3 or 5 numbers, a missing model, a version-1 file;
  - every instance's model is a key of 'models' whose file exists;
  - every rotation is a unit quaternion read in the stated [x, y, z, w] order that keeps the
    model upright: a tree's or sheep's +y stays within 30 degrees of the export's +y (read as
    [w, x, y, z] instead, trees would tip over, which is what this file format must prevent).
"""
import copy
import json
import math
import os
import shutil
import subprocess
import sys

try:
    import jsonschema
except ImportError:
    print("check_scene_schema: python3-jsonschema is missing (scripts/setup.sh installs it)", file=sys.stderr)
    sys.exit(1)


def rotate_up(q):
    """The image of +y under the unit quaternion q = [x, y, z, w]."""
    x, y, z, w = q
    # Column 1 of the rotation matrix.
    return (2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x))


def main():
    patchwork, schema_path, out = sys.argv[1], sys.argv[2], sys.argv[3]
    work = os.path.join(out, "scene-schema")
    shutil.rmtree(work, ignore_errors=True)
    subprocess.run([patchwork, "export", "--region", "0:1,0:1", "--out", work], check=True,
                   stdout=subprocess.DEVNULL)
    with open(schema_path) as f:
        schema = json.load(f)
    with open(os.path.join(work, "scene.json")) as f:
        scene = json.load(f)

    validator_class = jsonschema.Draft202012Validator
    validator_class.check_schema(schema)
    validator = validator_class(schema)
    errors = sorted(validator.iter_errors(scene), key=lambda e: list(e.path))
    for e in errors[:10]:
        print(f"check_scene_schema: scene.json at {list(e.path)}: {e.message}", file=sys.stderr)
    if errors:
        sys.exit(1)
    if not scene["instances"]:
        print("check_scene_schema: the export placed no objects: nothing to check", file=sys.stderr)
        sys.exit(1)

    # The schema must refuse what a careless writer or reader would produce.
    bad = []
    d = copy.deepcopy(scene); d["instances"][0]["rotation"] = d["instances"][0]["rotation"][:3]; bad.append(("3-number rotation", d))
    d = copy.deepcopy(scene); d["instances"][0]["rotation"].append(0.0); bad.append(("5-number rotation", d))
    d = copy.deepcopy(scene); del d["instances"][0]["model"]; bad.append(("instance without model", d))
    d = copy.deepcopy(scene); d["version"] = 1; bad.append(("version 1", d))
    d = copy.deepcopy(scene); del d["conventions"]; bad.append(("no conventions", d))
    d = copy.deepcopy(scene); d["light"]["intensity"] = 0; bad.append(("a dark sun", d))
    for what, doc in bad:
        if validator.is_valid(doc):
            print(f"check_scene_schema: the schema accepted a scene with {what}", file=sys.stderr)
            sys.exit(1)

    models = scene["models"]
    for name, path in models.items():
        if not os.path.isfile(os.path.join(work, path)):
            print(f"check_scene_schema: model '{name}' names a missing file {path}", file=sys.stderr)
            sys.exit(1)
    worst = 0.0
    for i, inst in enumerate(scene["instances"]):
        if inst["model"] not in models:
            print(f"check_scene_schema: instance {i} uses unknown model {inst['model']}", file=sys.stderr)
            sys.exit(1)
        q = inst["rotation"]
        norm = math.sqrt(sum(c * c for c in q))
        if abs(norm - 1.0) > 1e-4:
            print(f"check_scene_schema: instance {i}: rotation {q} is not a unit quaternion", file=sys.stderr)
            sys.exit(1)
        if inst["model"].startswith("cloud"):
            continue
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, rotate_up(q)[1]))))
        worst = max(worst, tilt)
        if tilt > 30.0:
            print(f"check_scene_schema: instance {i} ({inst['model']}) is tipped {tilt:.1f} degrees from upright "
                  f"when its rotation {q} is read as [x, y, z, w]", file=sys.stderr)
            sys.exit(1)
    print(f"check_scene_schema: {len(scene['instances'])} instances valid, {len(bad)} bad documents refused, "
          f"worst tilt {worst:.1f} degrees")


if __name__ == "__main__":
    main()
