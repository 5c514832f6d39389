// Ray casting and path tracing with Embree 3. The only file that includes Embree.
#include "pathtrace/scene_render.hpp"

#include "patchwork/cloud_model.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"
#include "patchwork/models.hpp"
#include "patchwork/scene_file.hpp"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace patchwork {

namespace {

enum Material : uint8_t { kGround, kWater, kObject, kCloud };

struct Face {
    glm::vec3 color;   // linear RGB
    glm::vec3 normal;  // unit, facing out
    Material material;
    ModelKind kind;    // for objects
    int32_t tint = -1; // water: index of its three vertex colours in Impl::tints, or -1
};

constexpr glm::vec3 kHorizon{0.62f, 0.74f, 0.88f};
constexpr glm::vec3 kZenith{0.20f, 0.42f, 0.80f};

float to_linear(uint8_t c) {
    const float v = c / 255.0f;
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}
uint8_t to_srgb(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    const float s = v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    return static_cast<uint8_t>(std::clamp(s * 255.0f + 0.5f, 0.0f, 255.0f));
}
// Filmic tone curve (Narkowicz's fit of ACES).
glm::vec3 tonemap(glm::vec3 x) {
    x *= 0.8f;
    return glm::clamp((x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
}

// Counter-based random numbers per (pixel, sample, dimension): the image is the same whatever
// the thread count.
struct Rng {
    uint64_t key;
    uint64_t n = 0;
    float next() { return static_cast<float>(hash_to_unit(mix64(key + 0x9e3779b97f4a7c15ull * ++n))); }
};

glm::vec3 cosine_hemisphere(const glm::vec3& n, float u, float v) {
    const float r = std::sqrt(u), phi = 6.2831853f * v;
    const glm::vec3 t = std::abs(n.x) > 0.5f ? glm::normalize(glm::cross(n, glm::vec3(0, 1, 0))) : glm::normalize(glm::cross(n, glm::vec3(1, 0, 0)));
    const glm::vec3 b = glm::cross(n, t);
    return glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * std::sqrt(std::max(0.0f, 1.0f - u)));
}

} // namespace

RenderMode parse_render_mode(const std::string& name) {
    static const char* const kNames[] = {"normal", "height", "flat", "wire", "fields", "trees", "sheep", "final", "pathtrace"};
    for (int k = 0; k < 9; ++k)
        if (name == kNames[k]) return static_cast<RenderMode>(k);
    throw Error("unknown render mode '" + name + "': expected normal, height, flat, wire, fields, trees, sheep, final or pathtrace");
}

struct RenderScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<glm::vec3> vertices;
    std::vector<uint32_t> indices;
    std::vector<Face> faces;
    std::vector<glm::vec3> tints;  // linear RGB, three per tinted face (TileMesh::vertex_colors)
    glm::dvec3 extent{0.0};
    float min_h = 1e9f, max_h = -1e9f;
    glm::vec3 sun = glm::normalize(SceneFile::Sun{}.direction);  // the way light travels

    void add(const TileMesh& m, const glm::dvec3& offset, const glm::quat& rot, float scale, Material mat, ModelKind kind) {
        const uint32_t base = static_cast<uint32_t>(vertices.size());
        for (const glm::vec3& p : m.positions) vertices.push_back(glm::vec3(offset) + rot * (p * scale));
        const bool tinted = m.vertex_colors.size() == m.positions.size();
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            indices.insert(indices.end(), {base + m.indices[3 * t], base + m.indices[3 * t + 1], base + m.indices[3 * t + 2]});
            const glm::u8vec3 c = m.face_colors[t];
            faces.push_back({{to_linear(c.r), to_linear(c.g), to_linear(c.b)}, glm::normalize(rot * m.face_normals[t]), mat, kind});
            if (!tinted) continue;
            faces.back().tint = static_cast<int32_t>(tints.size());
            for (int k = 0; k < 3; ++k) {
                const glm::u8vec3 v = m.vertex_colors[m.indices[3 * t + k]];
                tints.emplace_back(to_linear(v.r), to_linear(v.g), to_linear(v.b));
            }
        }
    }
    // The colour at barycentrics (u, v) of a hit: smooth where the mesh has vertex colours.
    glm::vec3 color_at(const Face& f, float u, float v) const {
        if (f.tint < 0) return f.color;
        const glm::vec3* c = &tints[static_cast<size_t>(f.tint)];
        return (1.0f - u - v) * c[0] + u * c[1] + v * c[2];
    }

    // The first hit along a ray: face index or -1, distance, barycentrics.
    int intersect(const glm::vec3& o, const glm::vec3& d, float& t, float& u, float& v) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh{};
        rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
        rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
        rh.ray.tnear = 0.01f, rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.mask = 0xffffffffu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1;
        t = rh.ray.tfar, u = rh.hit.u, v = rh.hit.v;
        return static_cast<int>(rh.hit.primID);
    }
    bool occluded(const glm::vec3& o, const glm::vec3& d) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay r{};
        r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
        r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
        r.tnear = 0.02f, r.tfar = std::numeric_limits<float>::infinity();
        r.mask = 0xffffffffu;
        rtcOccluded1(scene, &ctx, &r);
        return r.tfar < 0.0f;
    }
    glm::vec3 sky(const glm::vec3& d) const {
        const float up = std::clamp(d.y, 0.0f, 1.0f);
        glm::vec3 c = glm::mix(kHorizon, kZenith, std::pow(up, 0.5f)) * 0.9f;
        if (d.y < 0.0f) c = kHorizon * 0.9f;  // beyond the region: the haze colour
        return c;
    }
    glm::vec3 sun_radiance() const { return glm::vec3(1.0f, 0.95f, 0.85f) * 1.7f; }
    // Aerial perspective: clear for the first tenth of the way, then thickening linearly into
    // the horizon colour, complete at `end` (the edge of the scene): the far view fades out at
    // the horizon instead of a few hundred metres away.
    static float haze(float t, float end) {
        return std::clamp((t - 0.1f * end) / (0.9f * end), 0.0f, 1.0f);
    }

    glm::vec3 trace(glm::vec3 o, glm::vec3 d, Rng& rng, int bounces, float haze_end) const {
        glm::vec3 throughput(1.0f), radiance(0.0f);
        for (int b = 0; b <= bounces; ++b) {
            float t, u, v;
            const int f = intersect(o, d, t, u, v);
            if (f < 0) {
                radiance += throughput * sky(d);
                if (b == 0) radiance += throughput * glm::vec3(8.0f) * std::pow(std::max(0.0f, glm::dot(d, -sun)), 2000.0f);
                break;
            }
            const Face& face = faces[static_cast<size_t>(f)];
            if (b == 0) {
                // Aerial perspective on the first hit: part of the path is the haze's colour.
                const float h = haze(t, haze_end);
                radiance += throughput * kHorizon * 0.9f * h;
                throughput *= 1.0f - h;
            }
            glm::vec3 n = face.normal;
            if (glm::dot(n, d) > 0.0f) n = -n;
            const glm::vec3 p = o + d * t + n * 0.02f;
            // Water: a little glossy — sometimes a mirror bounce, slightly blurred.
            if (face.material == kWater && rng.next() < 0.35f) {
                glm::vec3 r = glm::reflect(d, n) + 0.04f * glm::vec3(rng.next() - 0.5f, rng.next() - 0.5f, rng.next() - 0.5f);
                o = p, d = glm::normalize(r);
                throughput *= glm::vec3(0.9f);
                continue;
            }
            const glm::vec3 albedo = face.material == kCloud ? glm::vec3(0.92f) : color_at(face, u, v);
            // Direct sun through a soft cone (soft shadows), clouds included as occluders.
            const glm::vec3 jitter = 0.015f * glm::vec3(rng.next() - 0.5f, rng.next() - 0.5f, rng.next() - 0.5f);
            const glm::vec3 l = glm::normalize(-sun + jitter);
            const float ndl = glm::dot(n, l);
            if (ndl > 0.0f && !occluded(p, l)) radiance += throughput * albedo * sun_radiance() * ndl;
            // Indirect: a cosine-weighted bounce (the sky is the rest of the light).
            throughput *= albedo;
            o = p, d = cosine_hemisphere(n, rng.next(), rng.next());
            if (b >= 1) {  // Russian roulette after the first bounce
                const float keep = std::clamp(std::max({throughput.r, throughput.g, throughput.b}), 0.1f, 0.95f);
                if (rng.next() > keep) break;
                throughput /= keep;
            }
        }
        return radiance;
    }
};

RenderScene::RenderScene(std::span<const Tile> tiles, const TileRegion& region)
    : RenderScene(tiles, {}, glm::dvec3(static_cast<double>(region.x0) * (tiles.empty() ? 0.0 : tiles[0].size_m), 0.0,
                                       static_cast<double>(region.z0) * (tiles.empty() ? 0.0 : tiles[0].size_m))) {}

RenderScene::RenderScene(std::span<const Tile> tiles, std::span<const TileMesh> terrain, const glm::dvec3& origin)
    : impl_(std::make_unique<Impl>()) {
    Impl& s = *impl_;
    const glm::quat identity(1, 0, 0, 0);
    std::vector<TileMesh> models;
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k) models.push_back(make_model(static_cast<ModelKind>(k)));
    for (size_t k = 0; k < tiles.size(); ++k) {
        const Tile& t = tiles[k];
        const glm::dvec3 off(static_cast<double>(t.key.x) * t.size_m - origin.x, 0.0, static_cast<double>(t.key.z) * t.size_m - origin.z);
        s.extent = glm::max(s.extent, off + glm::dvec3(t.size_m, 0.0, t.size_m));
        s.add(terrain.empty() ? t.terrain : terrain[k], off, identity, 1.0f, kGround, ModelKind::Count);
        s.add(t.water, off, identity, 1.0f, kWater, ModelKind::Count);
        for (const glm::vec3& p : t.terrain.positions) s.min_h = std::min(s.min_h, p.y), s.max_h = std::max(s.max_h, p.y);
        for (const Instance& i : t.objects.items) {
            const glm::dvec3 at = off + glm::dvec3(i.position);
            if (i.kind == ModelKind::Cloud) s.add(make_cloud(i.variant), at, instance_rotation(i), i.scale, kCloud, ModelKind::Cloud);
            else s.add(models[static_cast<size_t>(i.kind)], at, instance_rotation(i), i.scale, kObject, i.kind);
        }
    }
    s.device = rtcNewDevice(nullptr);
    if (!s.device) throw Error("Embree cannot create a device");
    s.scene = rtcNewScene(s.device);
    RTCGeometry g = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, s.vertices.data(), 0, sizeof(glm::vec3), s.vertices.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, s.indices.data(), 0, 3 * sizeof(uint32_t), s.indices.size() / 3);
    rtcCommitGeometry(g);
    rtcAttachGeometry(s.scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(s.scene);
}

RenderScene::~RenderScene() {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    if (impl_->device) rtcReleaseDevice(impl_->device);
}

size_t RenderScene::triangle_count() const { return impl_->faces.size(); }

RenderCamera RenderScene::default_camera() const {
    const Impl& s = *impl_;
    RenderCamera c;
    // From inside the region, looking diagonally across it; the haze hides its edges.
    const double ground = std::max(0.0f, s.min_h);
    c.eye = glm::dvec3(0.35 * s.extent.x, std::max<double>(ground + 140.0, s.max_h + 60.0), 0.35 * s.extent.z);
    c.look_at = glm::dvec3(0.72 * s.extent.x, ground, 0.8 * s.extent.z);
    return c;
}

RenderImage RenderScene::render(const RenderCamera& cam, const RenderOptions& opt) const {
    const Impl& s = *impl_;
    if (!(glm::length(cam.look_at - cam.eye) > 0.0)) throw Error("render: the camera and the point it looks at must differ");
    RenderImage img;
    img.width = opt.width, img.height = opt.height;
    img.rgb.assign(static_cast<size_t>(opt.width) * opt.height * 3, 0);
    img.hit_height.assign(static_cast<size_t>(opt.width) * opt.height, std::numeric_limits<float>::quiet_NaN());
    const glm::vec3 eye(cam.eye), fwd = glm::normalize(glm::vec3(cam.look_at - cam.eye));
    // Looking straight up or down, "up" is undefined: take north (-z) as the image's up then.
    const glm::vec3 side = glm::cross(fwd, glm::vec3(0, 1, 0));
    const glm::vec3 right = glm::length(side) > 1e-6f ? glm::normalize(side) : glm::normalize(glm::cross(fwd, glm::vec3(0, 0, -1)));
    const glm::vec3 up = glm::cross(right, fwd);
    const float th = std::tan(static_cast<float>(cam.fov_deg) * 0.5f * 3.14159265f / 180.0f);
    const float aspect = static_cast<float>(opt.width) / static_cast<float>(opt.height);
    const auto ray = [&](float px, float py) {
        const float x = (2.0f * px / opt.width - 1.0f) * th * aspect, y = (1.0f - 2.0f * py / opt.height) * th;
        return glm::normalize(fwd + right * x + up * y);
    };
    const bool pt = opt.mode == RenderMode::Pathtrace;
    const int passes = pt ? std::max(1, opt.spp) : 1;
    // The haze is complete at the scene's farthest corner from the eye, unless the caller says.
    float haze_end = static_cast<float>(opt.haze_end_m);
    if (!(haze_end > 0.0f)) {
        const double fx = std::max(std::abs(cam.eye.x), std::abs(cam.eye.x - s.extent.x));
        const double fz = std::max(std::abs(cam.eye.z), std::abs(cam.eye.z - s.extent.z));
        haze_end = static_cast<float>(std::max(1.0, std::hypot(fx, fz)));
    }
    std::vector<glm::vec3> accum(static_cast<size_t>(opt.width) * opt.height, glm::vec3(0.0f));
    constexpr int kBlock = 16;
    const int bx = (opt.width + kBlock - 1) / kBlock, by = (opt.height + kBlock - 1) / kBlock;
    // Progressive: the image improves pass by pass (a chunk of samples each).
    const int chunk = std::max(1, passes / 16);
    for (int pass = 0; pass < passes; pass += chunk) {
        const int upto = std::min(passes, pass + chunk);
        tbb::parallel_for(0, bx * by, [&](int b) {
            const int x0 = (b % bx) * kBlock, y0 = (b / bx) * kBlock;
            for (int y = y0; y < std::min(opt.height, y0 + kBlock); ++y)
                for (int x = x0; x < std::min(opt.width, x0 + kBlock); ++x) {
                    const size_t k = static_cast<size_t>(y) * opt.width + x;
                    if (pt) {
                        for (int smp = pass; smp < upto; ++smp) {
                            Rng rng{hash_coords(7, HashPurpose::PathTrace, x, y, smp)};
                            accum[k] += s.trace(eye, ray(x + rng.next(), y + rng.next()), rng, opt.max_bounces, haze_end);
                        }
                        continue;
                    }
                    float t, u, v;
                    const glm::vec3 d = ray(x + 0.5f, y + 0.5f);
                    const int f = s.intersect(eye, d, t, u, v);
                    glm::vec3 c;
                    if (f < 0) {
                        c = opt.mode == RenderMode::Final || opt.mode == RenderMode::Flat ? s.sky(d) : glm::vec3(0.55f, 0.65f, 0.8f);
                    } else {
                        const Face& face = s.faces[static_cast<size_t>(f)];
                        const glm::vec3 colour = s.color_at(face, u, v);
                        const glm::vec3 p = eye + d * t;
                        img.hit_height[k] = p.y;
                        glm::vec3 n = face.normal;
                        if (glm::dot(n, d) > 0.0f) n = -n;
                        const float lit = 0.35f + 0.75f * std::max(0.0f, glm::dot(n, -s.sun));
                        const float grey = face.material == kGround ? 0.55f : 0.8f;
                        switch (opt.mode) {
                        case RenderMode::Normal: c = glm::vec3(std::clamp((n.y - 0.5f) / 0.5f, 0.0f, 1.0f)); break;
                        case RenderMode::Height: c = glm::vec3(std::clamp((p.y - s.min_h) / std::max(1.0f, s.max_h - s.min_h), 0.0f, 1.0f)); break;
                        case RenderMode::Flat: c = colour * lit; break;
                        case RenderMode::Wire: {
                            // A line about 1.2 pixels wide whatever the distance: compare the
                            // distance to the nearest edge (barycentric × altitude) with a pixel's
                            // footprint at this depth.
                            const glm::vec3 &a = s.vertices[s.indices[3 * f]], &b = s.vertices[s.indices[3 * f + 1]], &cc = s.vertices[s.indices[3 * f + 2]];
                            const float area2 = glm::length(glm::cross(b - a, cc - a));
                            const float alt = area2 / std::max({glm::length(b - a), glm::length(cc - b), glm::length(a - cc)});
                            const float w = 1.0f - u - v;
                            const float pixel = 2.0f * t * th / static_cast<float>(opt.height);
                            const bool edge = face.material == kGround && std::min({u, v, w}) * alt < 0.6f * pixel;
                            c = edge ? glm::vec3(0.02f) : glm::vec3(grey) * lit;
                            break;
                        }
                        case RenderMode::Fields: c = face.material == kGround || face.material == kWater ? colour : glm::vec3(0.3f); break;
                        case RenderMode::Trees:
                            c = face.kind == ModelKind::HedgerowTree || face.kind == ModelKind::RoundTree || face.kind == ModelKind::Conifer
                                    ? glm::vec3(0.05f, 0.6f, 0.08f) * lit * 1.4f : glm::vec3(grey) * lit;
                            break;
                        case RenderMode::Sheep:
                            c = face.kind == ModelKind::Sheep ? glm::vec3(1.0f, 0.1f, 0.1f)
                                : (colour.g > colour.r * 1.2f && face.material == kGround ? glm::vec3(0.35f, 0.55f, 0.35f) : glm::vec3(grey)) * lit;
                            break;
                        case RenderMode::Final: {
                            const glm::vec3 l = -s.sun;
                            const float sunlit = glm::dot(n, l) > 0.0f && !s.occluded(p + n * 0.02f, l) ? glm::dot(n, l) : 0.0f;
                            c = colour * (0.5f * s.sky(n) + sunlit * s.sun_radiance());
                            if (face.material == kCloud) c = colour * (0.75f + 0.5f * sunlit);  // lit through
                            c = tonemap(c * 1.25f);
                            c = glm::pow(c, glm::vec3(2.2f));  // back to linear for the sRGB encode below
                            break;
                        }
                        case RenderMode::Pathtrace: break;
                        }
                        // Distance haze, so the edge of the region fades into the sky.
                        if (opt.mode == RenderMode::Final || opt.mode == RenderMode::Flat) c = glm::mix(c, kHorizon * 0.9f, Impl::haze(t, haze_end));
                    }
                    accum[k] = c;
                }
        });
        if (opt.progress) opt.progress(static_cast<double>(upto) / passes);
    }
    // Path-traced first hits, for the height buffer (tests use it).
    if (pt)
        tbb::parallel_for(0, opt.height, [&](int y) {
            for (int x = 0; x < opt.width; ++x) {
                float t, u, v;
                const glm::vec3 d = ray(x + 0.5f, y + 0.5f);
                if (s.intersect(eye, d, t, u, v) >= 0) img.hit_height[static_cast<size_t>(y) * opt.width + x] = (eye + d * t).y;
            }
        });
    for (size_t k = 0; k < accum.size(); ++k) {
        glm::vec3 c = accum[k];
        if (pt) c = tonemap(c / static_cast<float>(passes));
        else if (opt.mode == RenderMode::Final) c = glm::clamp(c, 0.0f, 1.0f);
        img.rgb[3 * k] = to_srgb(c.r), img.rgb[3 * k + 1] = to_srgb(c.g), img.rgb[3 * k + 2] = to_srgb(c.b);
    }
    return img;
}

} // namespace patchwork
