#include "serve/request_path.hpp"

#include <charconv>
#include <vector>

namespace patchwork::serve {

namespace {

Route refuse(int status, std::string reason) {
    Route r;
    r.status = status;
    r.reason = std::move(reason);
    return r;
}

// Why `p` may not name anything, or empty when its characters and segments are acceptable.
std::string unsafe(std::string_view p) {
    if (p.empty() || p[0] != '/') return "the path must start with '/'";
    for (const char c : p) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                        c == '-' || c == '/' || c == '%';
        if (!ok) return "the path has a character outside [A-Za-z0-9._/-]";
    }
    size_t start = 1;
    while (start <= p.size()) {
        const size_t end = std::min(p.find('/', start), p.size());
        const std::string_view seg = p.substr(start, end - start);
        if (seg == ".." || seg == ".") return "the path has a '" + std::string(seg) + "' segment";
        start = end + 1;
    }
    return {};
}

std::vector<std::string_view> segments(std::string_view p) {
    std::vector<std::string_view> out;
    size_t start = 1;
    while (start <= p.size()) {
        const size_t end = std::min(p.find('/', start), p.size());
        out.push_back(p.substr(start, end - start));
        start = end + 1;
    }
    return out;
}

// A canonical decimal: digits only, no sign, no leading zero (except "0" itself), in uint64.
bool decimal(std::string_view s, uint64_t& v) {
    if (s.empty() || s.size() > 20 || (s.size() > 1 && s[0] == '0')) return false;
    for (const char c : s)
        if (c < '0' || c > '9') return false;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && end == s.data() + s.size();
}

// /{kind}/{id}/{level}/{x}/{y}{ext}: the implicit tile, or a refusal. The id must be one this
// tileset names (implicit_tileset.hpp): another world's, version's or encoding's URL is not ours.
Route implicit(const std::vector<std::string_view>& seg, std::string_view ext, RouteKind kind, const ImplicitTileset& tileset) {
    const std::string name = std::string(seg[0]);
    Route r;
    if (kind == RouteKind::Subtree) {
        if (seg[1] != tileset.subtree_id())
            return refuse(404, "subtrees/" + std::string(seg[1].substr(0, 64)) + " is not this tileset's (see tileset.json: subtrees/" +
                                   tileset.subtree_id() + ")");
    } else if (seg[1] == tileset.content_id(TileCompression::Meshopt)) {
        r.compression = TileCompression::Meshopt;
    } else if (seg[1] == tileset.content_id(TileCompression::None)) {
        r.compression = TileCompression::None;
    } else {
        return refuse(404, "tiles/" + std::string(seg[1].substr(0, 64)) + " is not this world's content (see tileset.json: tiles/" +
                               tileset.content_id(tileset.delivery().compression) + ")");
    }
    std::string_view last = seg[4];
    if (last.size() <= ext.size() || last.substr(last.size() - ext.size()) != ext)
        return refuse(404, name + "/ holds only {id}/{level}/{x}/{y}" + std::string(ext) + " files");
    last.remove_suffix(ext.size());
    uint64_t level = 0, x = 0, y = 0;
    if (!decimal(seg[2], level) || !decimal(seg[3], x) || !decimal(last, y))
        return refuse(400, name + "/{id}/{level}/{x}/{y}: level, x and y must be plain decimal numbers");
    if (level > static_cast<uint64_t>(tileset.available_levels() - 1))
        return refuse(404, "level " + std::string(seg[2]) + " is beyond this tileset's deepest level, " +
                               std::to_string(tileset.available_levels() - 1));
    const ImplicitTile t{static_cast<int>(level), x, y};
    if (!tileset.in_tree(t))
        return refuse(404, "x and y at level " + std::to_string(level) + " are in 0.." +
                               std::to_string((uint64_t{1} << level) - 1));
    if (kind == RouteKind::Subtree) {
        if (!tileset.is_subtree_root(t))
            return refuse(404, "subtrees start at levels that are multiples of " + std::to_string(ImplicitTileset::kSubtreeLevels));
        if (!tileset.tile_available(t)) return refuse(404, "no subtree at " + describe(tileset, t) + ": outside what this tileset holds");
    } else if (!tileset.content_available(t)) {
        return refuse(404, t.depth == 0 ? "the root (level 0) has no content: it is not one of the world's tiles"
                                        : "no content at " + describe(tileset, t) + ": outside what this tileset holds");
    }
    r.kind = kind;
    r.tile = t;
    return r;
}

int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

} // namespace

std::string percent_decoded(std::string_view target) {
    std::string out;
    out.reserve(target.size());
    for (size_t i = 0; i < target.size(); ++i) {
        const int hi = target[i] == '%' && i + 2 < target.size() ? hex_digit(target[i + 1]) : -1;
        const int lo = hi >= 0 ? hex_digit(target[i + 2]) : -1;
        if (lo >= 0) {
            out.push_back(static_cast<char>(hi * 16 + lo));
            i += 2;
        } else {
            out.push_back(target[i]);
        }
    }
    return out;
}

Route route_request(std::string_view target, std::string_view path, const ImplicitTileset& tileset) {
    if (!target.empty() && target[0] != '/') return refuse(400, "only origin-form request targets ('/...') are served");
    for (const std::string_view p : {target, path})
        if (const std::string why = unsafe(p); !why.empty()) return refuse(400, "refused: " + why);
    if (path.find('%') != std::string_view::npos) return refuse(400, "refused: the decoded path still holds a '%'");
    // Runs of '/' count as one: 3d-tiles-renderer asks for "//tiles/..." when the tileset is
    // at the root. Harmless, since names are looked up, never opened: "//etc/passwd" is the
    // web file "etc/passwd", which no web root holds.
    std::string collapsed;
    collapsed.reserve(path.size());
    for (const char c : path)
        if (c != '/' || collapsed.empty() || collapsed.back() != '/') collapsed.push_back(c);
    path = collapsed;

    if (path == "/tileset.json") {
        Route r;
        r.kind = RouteKind::Tileset;
        return r;
    }
    const std::vector<std::string_view> seg = segments(path);
    if (seg[0] == "tiles" || seg[0] == "subtrees") {
        if (seg.size() != 5) return refuse(404, std::string(seg[0]) + "/ holds only {id}/{level}/{x}/{y} files (see tileset.json)");
        return seg[0] == "tiles" ? implicit(seg, ".glb", RouteKind::Tile, tileset)
                                 : implicit(seg, ".subtree", RouteKind::Subtree, tileset);
    }
    Route r;
    r.kind = RouteKind::WebFile;
    r.file = path == "/" ? "index.html" : std::string(path.substr(1));
    if (!r.file.empty() && r.file.back() == '/') r.file += "index.html";
    return r;
}

} // namespace patchwork::serve
