// The binary glTF container of a model GlbBuilder assembled: its JSON chunk and its binary chunk
// (buffers[0]), and, on request, every buffer view stored compressed by meshoptimizer
// (EXT_meshopt_compression). tinygltf holds the model but cannot write that extension (a
// buffer without data, a view's extension object), so the JSON is written here, with
// nlohmann::json, from the parts of the model Patchwork fills: the asset, scenes, nodes (with
// their extensions), meshes, materials, accessors, buffer views, buffers and the sun
// (KHR_lights_punctual). Deterministic: the same model gives the same bytes.
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <vector>

namespace patchwork::glb {

/// The GLB bytes of `model`, whose buffers[0] holds every view's bytes (the only buffer). With
/// `meshopt`, buffers[0] becomes each view encoded by meshoptimizer — index views of triangle
/// lists in its TRIANGLES mode, the rest in ATTRIBUTES mode — and the views read from a second,
/// fallback buffer without data, as EXT_meshopt_compression defines (listed as required:
/// a client without a decoder cannot draw it). Throws patchwork::Error for a model it cannot
/// write (a view without an accessor, an attribute stride meshoptimizer does not take).
/// `filters` names each view's meshopt filter ("EXPONENTIAL", "QUATERNION", "OCTAHEDRAL"; empty
/// or "" for none): those views' bytes are already in the filter's form.
std::vector<uint8_t> write_glb(const tinygltf::Model& model, bool meshopt, const std::vector<std::string>& filters = {});

} // namespace patchwork::glb
