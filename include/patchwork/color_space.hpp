// Colour spaces of what Patchwork writes. Tile content keeps 8-bit sRGB face colours
// (TileMesh::face_colors); glTF vertex colours and OBJ/MTL `Kd` are linear RGB, which is how
// glTF and most OBJ readers (Blender among them) take them. Output only: std::pow is allowed
// here because no tile content depends on it (DESIGN.md §2).
#pragma once

#include <cstdint>

namespace patchwork {

/// The linear value in [0, 1] of an 8-bit sRGB channel (the sRGB transfer function, IEC 61966-2-1).
float srgb8_to_linear(uint8_t c);

} // namespace patchwork
