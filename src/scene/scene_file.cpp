#include "patchwork/scene_file.hpp"

#include "patchwork/error.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

namespace patchwork {

glm::quat instance_rotation(const Instance& i) {
    const glm::quat yaw = glm::angleAxis(i.yaw, glm::vec3(0, 1, 0));
    const glm::vec3 up = glm::normalize(i.up);
    const glm::vec3 axis = glm::cross(glm::vec3(0, 1, 0), up);
    const float len = glm::length(axis);
    const glm::quat tilt = len > 1e-7f ? glm::angleAxis(std::asin(std::min(1.0f, len)), axis / len) : glm::quat(1, 0, 0, 0);
    return glm::normalize(tilt * yaw);
}

void SceneFile::write(std::ostream& out) const {
    nlohmann::ordered_json j;
    j["format"] = "patchwork-scene";
    j["version"] = kSceneFileVersion;
    // Self-describing: a reader needs neither this code nor the README to get the frame, the
    // units and the component order right (docs/scene.schema.json is the schema).
    j["conventions"] = {
        {"units", "metres"},
        {"up_axis", "+y"},
        {"handedness", "right"},
        {"position", "[x, y, z]: the model's origin (the base of its trunk or body), metres in the export frame"},
        {"rotation", "unit quaternion [x, y, z, w] (glTF's order): from the model's frame, whose +y is up, to the export frame"},
        {"scale", "uniform factor applied before the rotation"},
        {"light_direction", "[x, y, z]: the unit vector the light travels along"},
        {"light_color", "linear RGB in [0, 1]"},
        {"light_intensity", "illuminance in lux, as KHR_lights_punctual's directional light"}};
    j["light"] = {{"type", "directional"},
                  {"direction", {sun_.direction.x, sun_.direction.y, sun_.direction.z}},
                  {"color", {sun_.color.r, sun_.color.g, sun_.color.b}},
                  {"intensity", sun_.intensity}};
    nlohmann::ordered_json models = nlohmann::ordered_json::object();
    for (const auto& [name, file] : models_) models[name] = file;
    j["models"] = models;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const Entity& e : entities_)
        list.push_back({{"model", e.model},
                        {"position", {e.position.x, e.position.y, e.position.z}},
                        {"rotation", {e.rotation.x, e.rotation.y, e.rotation.z, e.rotation.w}},
                        {"scale", e.scale}});
    j["instances"] = list;
    out << j.dump(1) << "\n";
}

SceneFile SceneFile::read(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error("cannot read scene file '" + path + "'");
    SceneFile s;
    try {
        const nlohmann::json j = nlohmann::json::parse(in);
        if (j.at("format") != "patchwork-scene") throw Error("'" + path + "' is not a Patchwork scene file");
        const int version = j.at("version").get<int>();
        if (version != 1 && version != kSceneFileVersion)
            throw Error("'" + path + "': scene file version " + std::to_string(version) + " is not supported (1 or " +
                        std::to_string(kSceneFileVersion) + ")");
        for (const auto& [name, file] : j.at("models").items()) s.models_[name] = file.get<std::string>();
        const auto& l = j.at("light");
        s.sun_.direction = {l.at("direction")[0], l.at("direction")[1], l.at("direction")[2]};
        s.sun_.color = {l.at("color")[0], l.at("color")[1], l.at("color")[2]};
        s.sun_.intensity = l.at("intensity");
        for (const auto& e : j.at("instances")) {
            Entity x;
            x.model = e.at("model").get<std::string>();
            if (!s.models_.count(x.model)) throw Error("'" + path + "': instance of unknown model '" + x.model + "'");
            x.position = {e.at("position")[0], e.at("position")[1], e.at("position")[2]};
            const auto& r = e.at("rotation");
            // Version 1 wrote [w, x, y, z]; glm::quat's constructor takes (w, x, y, z).
            x.rotation = version == 1 ? glm::quat(r.at(0), r.at(1), r.at(2), r.at(3)) : glm::quat(r.at(3), r.at(0), r.at(1), r.at(2));
            x.scale = e.at("scale");
            s.entities_.push_back(x);
        }
    } catch (const nlohmann::json::exception& e) {
        throw Error("'" + path + "' is not a valid scene file: " + e.what());
    }
    return s;
}

} // namespace patchwork
