// The options serve and export --format 3dtiles share for how a tileset is delivered:
// --compression (meshopt or none) and --georeference LAT,LON[,HEIGHT].
#pragma once

#include "tiles3d/implicit_tileset.hpp"

#include "cli/command_line.hpp"

#include <string>

namespace patchwork::cli {

/// Declares --compression and --georeference on `cl`, filling `delivery` when parsed;
/// `compression_default` is what --help says the default is.
void add_delivery_options(CommandLine& cl, TilesetDelivery& delivery, const std::string& compression_default = "meshopt");

/// Parses "LAT,LON" or "LAT,LON,HEIGHT" (WGS84 degrees in [-90, 90] and [-180, 180], metres
/// above the ellipsoid in [-11000, 100000]); throws UsageError naming --georeference otherwise.
Georeference parse_georeference(const std::string& text);

} // namespace patchwork::cli
