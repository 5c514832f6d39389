// patchwork bake: generate a region into a tile cache, resumably.
#include "cli_args.hpp"
#include "commands.hpp"
#include "progress_bar.hpp"

#include "patchwork/bake.hpp"

#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace patchwork::cli {

namespace {

void parse_shard(const std::string& text, uint32_t& k, uint32_t& n) {
    const size_t slash = text.find('/');
    const auto num = [&](std::string_view s, uint32_t& v) {
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        return r.ec == std::errc() && r.ptr == s.data() + s.size() && !s.empty();
    };
    if (slash == std::string::npos || !num(std::string_view(text).substr(0, slash), k) || !num(std::string_view(text).substr(slash + 1), n) ||
        n == 0 || k >= n)
        throw UsageError("--shard " + text + ": expected K/N with 0 <= K < N, e.g. --shard 2/8");
}

} // namespace

int run_bake(const std::vector<std::string>& argv) {
    const Args args("bake", argv, {{"region"}, {"levels"}, {"cache"}, {"threads"}, {"shard"}, {"force-new", false}, {"quiet", false}});
    BakeOptions opt;
    opt.region = parse_region_option("region", args.required("region"));
    if (auto l = args.get("levels")) parse_levels(*l, opt.level_min, opt.level_max);
    const std::string path = args.required("cache");
    opt.threads = static_cast<int>(args.get_int("threads", 1, 1024).value_or(0));
    // Under Slurm, the cores the job asked for (--cpus-per-task), not every core of the node.
    if (!args.has("threads"))
        if (const char* env = std::getenv("SLURM_CPUS_PER_TASK")) {
            int n = 0;
            const auto r = std::from_chars(env, env + std::strlen(env), n);
            if (r.ec == std::errc() && *r.ptr == '\0' && n >= 1 && n <= 1024) opt.threads = n;
        }
    if (auto s = args.get("shard")) parse_shard(*s, opt.shard_k, opt.shard_n);
    opt.force_new = args.has("force-new");
    const WorldParams params = args.world();

    ProgressBar::Options shown;
    shown.unit = "tiles";
    shown.lines_off_terminal = true;  // a bake under Slurm logs a line every 5 s
    shown.quiet = args.has("quiet");
    BakeResult r;
    {
        ProgressBar bar("bake", shown);
        opt.progress = [&](const BakeProgress& p) { bar.update(p.done, p.total); };
        r = bake(path, params, opt);
    }
    std::printf("baked %" PRIu64 " tiles into %s in %.2f s (%.1f tiles/s); %" PRIu64 " of the %" PRIu64
                " tiles in this %s were already there\n",
                r.generated, path.c_str(), r.seconds, r.seconds > 0 ? static_cast<double>(r.generated) / r.seconds : 0.0, r.already,
                r.in_region, opt.shard_n > 1 ? "shard" : "region");
    return 0;
}

} // namespace patchwork::cli
