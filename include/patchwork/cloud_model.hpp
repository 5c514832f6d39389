// Low-poly clouds made with OpenVDB: a union of narrow-band level-set spheres whose count,
// sizes and offsets come from the cloud's seed, meshed by adaptive volumeToMesh so that every
// cloud is unique and faceted. OpenVDB is included by src/clouds/cloud_model.cpp only.
#pragma once

#include "patchwork/instances.hpp"
#include "patchwork/tile_mesh.hpp"

#include <cstdint>

namespace patchwork {

/// The cloud of seed `variant`: metres, y up, centred on the origin, about 30–70 m long.
/// `voxel_m` sets the facet size: 2 m (the default) is the close-up look; a far cloud a few
/// pixels across can take 6 m (about a tenth of the triangles, the same silhouette).
/// Cost: a few milliseconds.
TileMesh make_cloud(uint32_t variant, float voxel_m = 2.0f);

} // namespace patchwork
