#!/usr/bin/env bash
# Regenerates docs/gallery/: the paper's correctness views of the default world and the
# path-traced quality shots (a bay, a pasture with sheep, mountains over the fields, clouds over
# a valley) and the hero image. Takes about 10 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
out=docs/gallery
mkdir -p "$out"
pw=build/patchwork
region="--region -8:3,-4:4 --above-ground"

# Correctness views, all from one camera over farmland towards the mountains.
view="--camera 2500,150,1400 --look-at 1500,0,900"
for mode in normal height flat wire fields trees final; do
  $pw render $region $view --mode "$mode" --size 960x540 --out "$out/$mode.png"
done
# Sheep are small: a closer look over the pastures.
$pw render $region --camera 2000,45,950 --look-at 2200,0,1150 --mode sheep --size 960x540 --out "$out/sheep.png"

# Quality shots, path traced.
$pw render $region --mode pathtrace --spp 64 --size 960x540 --camera 2300,110,500 --look-at 3000,0,1100 --out "$out/bay.png"
$pw render $region --mode pathtrace --spp 64 --size 960x540 --camera 2050,14,1000 --look-at 2160,2,1090 --fov 50 --out "$out/pasture.png"
$pw render $region --mode pathtrace --spp 64 --size 960x540 --camera 2300,60,1100 --look-at 800,250,1000 --out "$out/mountains.png"
$pw render $region --mode pathtrace --spp 64 --size 960x540 --camera 1700,40,700 --look-at 2200,200,1600 --fov 70 --out "$out/clouds.png"
$pw render $region --mode pathtrace --spp 128 --size 1600x900 --camera 2400,70,1200 --look-at 900,230,1000 --fov 60 --out "$out/hero.png"
# To the horizon: the level-of-detail cut for a camera 300 m up (no --region), path traced.
$pw render --camera 0,300,0 --look-at 3000,150,3000 --mode pathtrace --spp 48 --size 1280x720 --out "$out/horizon.png"
echo "gallery: wrote $(ls "$out" | wc -l) images to $out"
