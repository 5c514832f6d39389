"""Opens a Patchwork scene.glb in Blender (3.4, Debian) as a user would, and reports what came in.

usage: blender -b --factory-startup --python check_scene.py -- SCENE.glb OUT.png [INTENSITY_LUX]

Imports with the glTF importer's defaults, renders one small Cycles frame on the CPU from a
camera above the scene looking at its middle (Blender's default Filmic view, exposure 0), and
prints one JSON line: the sun's strength as imported (W/m²), the objects and instances, the
mean display value of the frame and the share of clipped and black pixels. With INTENSITY_LUX,
the sun's glTF intensity is replaced first (to compare values); the importer's own conversion,
lux / 683, is applied the same way.
"""
import json
import math
import sys

import bpy
import numpy
from mathutils import Vector

# Debian 12 pairs Blender 3.4 with numpy 1.24, which removed the np.bool alias that 3.4's glTF
# importer still uses for some files; restore it (this script only, not the files we write).
if not hasattr(numpy, "bool"):
    numpy.bool = bool

argv = sys.argv[sys.argv.index("--") + 1:]
scene_path, out_path = argv[0], argv[1]
override = float(argv[2]) if len(argv) > 2 else None

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=scene_path)
scene = bpy.context.scene

suns = [o for o in scene.objects if o.type == "LIGHT" and o.data.type == "SUN"]
if override is not None:
    for s in suns:
        s.data.energy = override / 683.0

meshes = [o for o in scene.objects if o.type == "MESH"]
lo = Vector((math.inf,) * 3)
hi = Vector((-math.inf,) * 3)
for o in meshes:
    for c in o.bound_box:
        w = o.matrix_world @ Vector(c)
        lo = Vector(map(min, lo, w))
        hi = Vector(map(max, hi, w))
centre = (lo + hi) / 2
size = max(hi.x - lo.x, hi.y - lo.y)

# A sky as bright as a clear day's relative to the sun (Blender's default world is dark grey).
world = bpy.data.worlds.new("sky")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs[0].default_value = (0.35, 0.5, 0.8, 1.0)
world.node_tree.nodes["Background"].inputs[1].default_value = (suns[0].data.energy if suns else 1.0) * 0.15
scene.world = world

cam_data = bpy.data.cameras.new("cam")
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
cam.location = centre + Vector((0.0, -0.9 * size, 0.55 * size))
cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
scene.camera = cam

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 8
scene.cycles.use_denoising = False  # Debian builds Blender without OpenImageDenoise
scene.render.resolution_x, scene.render.resolution_y = 160, 90
scene.render.filepath = out_path
bpy.ops.render.render(write_still=True)

img = bpy.data.images.load(out_path)
px = list(img.pixels)
values = [(px[i] + px[i + 1] + px[i + 2]) / 3 for i in range(0, len(px), 4)]
n = len(values)
print("BLENDER_SCENE " + json.dumps({
    "sun_strength_w_m2": suns[0].data.energy if suns else None,
    "suns": len(suns),
    "mesh_objects": len(meshes),
    "mean_display_value": sum(values) / n,
    "clipped_share": sum(v > 0.98 for v in values) / n,
    "black_share": sum(v < 0.02 for v in values) / n,
}))
