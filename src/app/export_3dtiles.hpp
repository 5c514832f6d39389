// export --format 3dtiles: a region's tiles of some levels as a static 3D Tiles 1.1 tileset.
#pragma once

#include "cli_args.hpp"

namespace patchwork::cli {

/// The export for parsed `args` (--region, --levels, --root-level, --out, --threads,
/// --no-viewer); returns the exit status.
int export_3dtiles(const Args& args);

} // namespace patchwork::cli
