#include "viewer/panel.hpp"

#include "patchwork/error.hpp"
#include "scene/image_heightfield.hpp"
#include "tile/color_mapper.hpp"
#include "tile/grid_mesh.hpp"

#include <imgui.h>

#include <algorithm>

namespace patchwork::viewer {

void Panel::draw(Camera& cam, ViewSettings& view, ViewerWorld& world, render::Renderer& renderer, const FrameStats& stats) {
    if (!visible_) return;
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
    ImGui::Begin("Patchwork");
    ImGui::Text("%s mode at (%.0f, %.0f, %.0f)", cam.walk ? "walk" : "fly", cam.eye.x, cam.eye.y, cam.eye.z);
    const char* modes[] = {"final", "grey by normal", "grey by height", "field patchwork", "tiles by level"};
    int m = static_cast<int>(view.mode);
    if (ImGui::Combo("view", &m, modes, 5)) view.mode = static_cast<render::ViewMode>(m);
    ImGui::Checkbox("wireframe", &view.wireframe);
    float r = static_cast<float>(view.view_distance_m);
    if (ImGui::SliderFloat("view distance (m)", &r, 1000.0f, 100000.0f, "%.0f", ImGuiSliderFlags_Logarithmic)) view.view_distance_m = r;
    float pe = static_cast<float>(view.pixel_error);
    if (ImGui::SliderFloat("pixel error", &pe, 0.5f, 16.0f, "%.1f", ImGuiSliderFlags_Logarithmic)) view.pixel_error = pe;
    ImGui::Text("drawn: %zu tiles, levels", world.drawn().tiles.size());
    for (const auto& [level, count] : stats.tiles_per_level()) ImGui::SameLine(), ImGui::Text("L%d:%zu", level, count);
    ImGui::Separator();
    world_section(world, renderer);
    ImGui::Separator();
    image_section(cam, renderer);
    if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
    ImGui::Separator();
    const StreamerStats st = world.stats();
    ImGui::Text("tiles wanted %zu  resident %zu  in flight %zu  ready %zu", st.wanted, st.resident, st.in_flight, st.ready);
    ImGui::Text("generated %llu (%.1f/s)  dropped %llu  cancelled %llu", static_cast<unsigned long long>(st.generated), st.tiles_per_s,
                static_cast<unsigned long long>(st.dropped), static_cast<unsigned long long>(st.cancelled));
    const auto [median, p99] = stats.recent_frame_ms(180);
    ImGui::Text("frame ms: median %.2f  p99 %.2f", median, p99);
    ImGui::End();
}

// The paper's GUI: the world's parameters and Generate.
void Panel::world_section(ViewerWorld& world, render::Renderer& renderer) {
    int seed = static_cast<int>(edit_.seed);
    if (ImGui::InputInt("seed", &seed)) edit_.seed = std::max(0, seed);
    float sx = static_cast<float>(edit_.scale.x), sy = static_cast<float>(edit_.scale.y), sz = static_cast<float>(edit_.scale.z);
    ImGui::SliderFloat("X scale", &sx, 0.25f, 4.0f), ImGui::SliderFloat("Y scale", &sy, 0.25f, 4.0f), ImGui::SliderFloat("Z scale", &sz, 0.25f, 4.0f);
    edit_.scale = {sx, sy, sz};
    int oct = static_cast<int>(edit_.noise.octaves);
    if (ImGui::SliderInt("octaves", &oct, 1, 12)) edit_.noise.octaves = oct;
    float wl = static_cast<float>(edit_.noise.wavelength_m);
    if (ImGui::SliderFloat("wavelength (m)", &wl, 128.0f, 8192.0f)) edit_.noise.wavelength_m = wl;
    float water = static_cast<float>(edit_.water.level_m);
    if (ImGui::SliderFloat("water level (m)", &water, -20.0f, 60.0f)) edit_.water.level_m = water;
    float cell = static_cast<float>(edit_.fields.cell_size_m);
    if (ImGui::SliderFloat("field size (m)", &cell, 30.0f, 400.0f)) edit_.fields.cell_size_m = cell;
    float err = static_cast<float>(edit_.sampling.max_error * 1000.0);
    if (ImGui::SliderFloat("max error (1/1000)", &err, 0.1f, 5.0f)) edit_.sampling.max_error = err / 1000.0;
    if (ImGui::Button("Generate")) {
        try {
            edit_.validate();
            world.regenerate(edit_, renderer);
            message_.clear();
        } catch (const Error& e) {
            message_ = e.what();
        }
    }
}

// The paper's first milestone: a heightfield from a greyscale PNG, with X/Y/Z scaling.
void Panel::image_section(Camera& cam, render::Renderer& renderer) {
    ImGui::InputText("image", image_path_, sizeof image_path_);
    ImGui::InputFloat3("image X/Y/Z scale", image_scale_);
    if (ImGui::Button("Show image heightfield")) {
        try {
            const ImageHeightfield img = load_heightfield_image(image_path_);
            ColorMapper::Bands b;
            b.min_height_m = 0.0, b.max_height_m = image_scale_[1], b.water_level_m = 0.0;
            b.beach_height_m = 0.02 * image_scale_[1], b.snow_line_m = 0.75 * image_scale_[1];
            image_mesh_ = std::make_unique<TileMesh>(grid_mesh(img.width, img.height, img.values,
                                                               {image_scale_[0], image_scale_[1], image_scale_[2]},
                                                               ColorMapper(ColorMode::Terrain, b)));
            renderer.set_standalone(image_mesh_.get());
            cam.eye = {img.width * image_scale_[0] * 0.5, image_scale_[1] * 2.0 + 50.0, -img.height * image_scale_[2] * 0.3};
            cam.yaw = 1.57, cam.pitch = -0.5;
            message_.clear();
        } catch (const Error& e) {
            message_ = e.what();
        }
    }
    ImGui::SameLine();
    if (ImGui::Button("Back to the world")) renderer.set_standalone(nullptr), image_mesh_.reset();
}

} // namespace patchwork::viewer
