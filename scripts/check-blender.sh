#!/usr/bin/env bash
# Opens what `patchwork export --format gltf` writes in Blender (Debian 12's 3.4) and checks
# that it arrives as a user expects: the sun lights the scene (neither black nor
# clipped, in Blender's default Filmic view at exposure 0), with --instancing nodes every
# tree and sheep arrives as an object (with the default gpu instancing Blender 3.4 drops them),
# a --quantize file (KHR_mesh_quantization) renders as the float one does, and the OBJ export's
# materials arrive with their Kd as the linear value of the face colour (tests/blender/
# check_obj_colors.py), the colours the glTF shows.
# Not part of CI: Blender is a large package. Installs blender and python3-numpy if missing.
#
# usage: scripts/check-blender.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
missing=()
for p in blender python3-numpy; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
report() {  # report DIR: Blender's JSON line for DIR/scene.glb
  blender -b --factory-startup --python tests/blender/check_scene.py -- "$1/scene.glb" "$1/render.png" 2>&1 |
    sed -n 's/^BLENDER_SCENE //p'
}
"$build/patchwork" export --region 0:1,0:1 --format gltf --instancing nodes --out "$work/nodes" >/dev/null
"$build/patchwork" export --region 0:1,0:1 --format gltf --instancing gpu --out "$work/gpu" >/dev/null
"$build/patchwork" export --region 0:1,0:1 --format gltf --instancing nodes --quantize --out "$work/quantized" >/dev/null
nodes=$(report "$work/nodes")
gpu=$(report "$work/gpu")
quantized=$(report "$work/quantized")
echo "blender, --instancing nodes:            $nodes"
echo "blender, --instancing gpu:              $gpu"
echo "blender, --instancing nodes --quantize: $quantized"
python3 - "$nodes" "$gpu" "$quantized" <<'PY'
import json, sys
nodes, gpu, quantized = (json.loads(a) for a in sys.argv[1:4])
problems = []
if nodes["suns"] != 1: problems.append(f"{nodes['suns']} suns imported")
if not 0.3 <= nodes["mean_display_value"] <= 0.75: problems.append(f"mean display value {nodes['mean_display_value']:.2f} (0.3 .. 0.75 expected)")
if nodes["clipped_share"] > 0.05: problems.append(f"{100 * nodes['clipped_share']:.1f}% of pixels clipped")
if nodes["black_share"] > 0.05: problems.append(f"{100 * nodes['black_share']:.1f}% of pixels black")
if nodes["mesh_objects"] <= gpu["mesh_objects"]: problems.append("--instancing nodes brought no more objects than gpu instancing")
if quantized["mesh_objects"] != nodes["mesh_objects"]: problems.append("the quantized file brought another number of objects")
if abs(quantized["mean_display_value"] - nodes["mean_display_value"]) > 0.01: problems.append("the quantized file renders differently")
for p in problems: print("check-blender: " + p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY
"$build/patchwork" export --region 0:1,0:1 --out "$work/obj" >/dev/null
blender -b --factory-startup --python tests/blender/check_obj_colors.py -- "$work/obj/heightfield.obj" 2>&1 |
  sed -n 's/^BLENDER_OBJ /blender, OBJ materials:                /p'
blender -b --factory-startup --python tests/blender/check_obj_colors.py -- "$work/obj/heightfield.obj" >/dev/null 2>&1 ||
  { echo "check-blender: the OBJ's materials do not arrive as linear face colours" >&2; exit 1; }
echo "check-blender: ok"
