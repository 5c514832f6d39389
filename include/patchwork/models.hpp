// Procedural low-poly models (no downloaded models): a fluffy sheep, a round tree, a conifer,
// a hedgerow bush. Each is a flat-shaded TileMesh in model space: metres, y up, the base at the
// origin, facing +x. They are the same on every call and every machine (only +, *, / and sqrt).
#pragma once

#include "patchwork/instances.hpp"
#include "patchwork/tile_mesh.hpp"

namespace patchwork {

/// The model of an instance kind; empty for ModelKind::Cloud (each cloud has its own shape:
/// make_cloud in cloud_model.hpp).
TileMesh make_model(ModelKind kind);

} // namespace patchwork
