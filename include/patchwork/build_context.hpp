// BuildContext: the first argument of every pipeline stage (DESIGN.md §1). It carries
// per-stage timers and an optional log. Its default does nothing and costs nothing: timers
// only read the clock when `timing` is set.
#pragma once

#include <array>
#include <chrono>
#include <functional>
#include <string_view>

namespace patchwork {

/// The stages of build_tile, in pipeline order.
enum class Stage : int { Heights, Fields, Border, Points, Mesh, Shade, Water, Scatter, Finish, Count };
inline constexpr int kStageCount = static_cast<int>(Stage::Count);

/// Lower-case stage name ("heights", "border", ...), as printed in stage_ms.
const char* stage_name(Stage stage);

struct BuildContext {
    bool timing = false;                        ///< measure stage times into stage_ms
    std::array<double, kStageCount> stage_ms{}; ///< accumulated milliseconds per stage
    std::function<void(std::string_view)> log;  ///< optional; stages call it for notable events

    void reset_timers() { stage_ms.fill(0.0); }
};

/// Adds the time from construction to destruction to ctx.stage_ms[stage] when timing is on.
class ScopedStageTimer {
public:
    ScopedStageTimer(BuildContext& ctx, Stage stage) : ctx_(ctx), stage_(stage) {
        if (ctx_.timing) start_ = std::chrono::steady_clock::now();
    }
    ~ScopedStageTimer() {
        if (!ctx_.timing) return;
        const auto end = std::chrono::steady_clock::now();
        ctx_.stage_ms[static_cast<int>(stage_)] +=
            std::chrono::duration<double, std::milli>(end - start_).count();
    }
    ScopedStageTimer(const ScopedStageTimer&) = delete;
    ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;

private:
    BuildContext& ctx_;
    Stage stage_;
    std::chrono::steady_clock::time_point start_{};
};

} // namespace patchwork
