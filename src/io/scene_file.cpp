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
    j["version"] = 1;
    j["units"] = "metres, y up";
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
                        {"rotation", {e.rotation.w, e.rotation.x, e.rotation.y, e.rotation.z}},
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
            x.rotation = glm::quat(e.at("rotation")[0], e.at("rotation")[1], e.at("rotation")[2], e.at("rotation")[3]);
            x.scale = e.at("scale");
            s.entities_.push_back(x);
        }
    } catch (const nlohmann::json::exception& e) {
        throw Error("'" + path + "' is not a valid scene file: " + e.what());
    }
    return s;
}

} // namespace patchwork
