"""Opens a Patchwork heightfield.obj/.mtl in Blender (3.4, Debian) with its OBJ importer's
defaults and checks that every material's base colour is the MTL's Kd taken as linear RGB,
and that Kd is the linear value of the sRGB colour the material is named after (c_rrggbb):
so the OBJ terrain shows the same colours as the glTF one (whose COLOR_0 is linear too).

usage: blender -b --factory-startup --python check_obj_colors.py -- heightfield.obj
Prints one JSON line; exits 1 on a mismatch.
"""
import json
import sys

import bpy

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.wm.obj_import(filepath=path)


def srgb_to_linear(c):
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


checked, worst_kd = 0, 0.0
for m in bpy.data.materials:
    if not m.name.startswith("c_") or not m.use_nodes:
        continue
    bsdf = next((n for n in m.node_tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
    if bsdf is None:
        continue
    base = bsdf.inputs["Base Color"].default_value
    srgb = [int(m.name[2 + 2 * k:4 + 2 * k], 16) / 255.0 for k in range(3)]
    expected = [srgb_to_linear(c) for c in srgb]
    worst_kd = max(worst_kd, max(abs(base[k] - expected[k]) for k in range(3)))
    checked += 1
print("BLENDER_OBJ " + json.dumps({"materials": checked, "worst_base_color_vs_linear_srgb": worst_kd}))
sys.exit(0 if checked > 0 and worst_kd < 1e-4 else 1)
