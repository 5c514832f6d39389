// The viewer's panel (Tab): the view (mode, wireframe, view distance, pixel error) and what is
// drawn per level; the world's parameters the paper's GUI has — seed, X/Y/Z scaling, noise,
// water, field size, error bound — and its Generate button; a heightfield from a PNG with X/Y/Z
// scaling; the streaming figures and frame times.
#pragma once

#include "patchwork/tile_mesh.hpp"
#include "patchwork/world_params.hpp"
#include "render/renderer.hpp"
#include "viewer/camera.hpp"
#include "viewer/frame_stats.hpp"
#include "viewer/viewer_world.hpp"

#include <memory>
#include <string>

namespace patchwork::viewer {

/// What the panel may change.
struct ViewSettings {
    render::ViewMode mode = render::ViewMode::Final;
    bool wireframe = false;
    double view_distance_m = 30000.0;
    double pixel_error = 2.0;
};

class Panel {
public:
    /// Starts from the world the viewer shows.
    explicit Panel(const WorldParams& world, bool visible) : edit_(world), visible_(visible) {}

    void toggle() { visible_ = !visible_; }

    /// Builds this frame's panel (between ImGuiLayer::begin_frame and end_frame) when it is
    /// visible, and carries out its buttons: Generate restarts `world` with the edited
    /// parameters (a bad value is shown in the panel, not thrown); the image buttons show a
    /// PNG heightfield in `renderer` instead of the world, or the world again.
    void draw(Camera& camera, ViewSettings& view, ViewerWorld& world, render::Renderer& renderer, const FrameStats& stats);

private:
    void world_section(ViewerWorld& world, render::Renderer& renderer);
    void image_section(Camera& camera, render::Renderer& renderer);

    WorldParams edit_;  // the panel's editable copy of the world
    bool visible_;
    char image_path_[512] = "";
    float image_scale_[3] = {1.0f, 80.0f, 1.0f};
    std::unique_ptr<TileMesh> image_mesh_;  // shown by the renderer while set
    std::string message_;                   // the last error of a button
};

} // namespace patchwork::viewer
