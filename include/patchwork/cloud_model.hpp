// Low-poly clouds made with OpenVDB: a union of narrow-band level-set spheres whose count,
// sizes and offsets come from the cloud's seed, meshed by adaptive volumeToMesh so that every
// cloud is unique and faceted. OpenVDB is included by src/assets/cloud_model.cpp only.
#pragma once

#include "patchwork/tile_mesh.hpp"

#include <cstdint>

namespace patchwork {

/// The cloud of seed `variant`: metres, y up, centred on the origin, about 30–70 m long.
/// Cost: a few milliseconds (voxels of 2 m).
TileMesh make_cloud(uint32_t variant);

} // namespace patchwork
