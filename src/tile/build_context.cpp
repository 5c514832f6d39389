#include "patchwork/build_context.hpp"

namespace patchwork {

const char* stage_name(Stage stage) {
    switch (stage) {
    case Stage::Heights: return "heights";
    case Stage::Fields: return "fields";
    case Stage::Border: return "border";
    case Stage::Points: return "points";
    case Stage::Mesh: return "mesh";
    case Stage::Shade: return "shade";
    case Stage::Water: return "water";
    case Stage::Scatter: return "scatter";
    case Stage::Finish: return "finish";
    case Stage::Count: break;
    }
    return "?";
}

} // namespace patchwork
