# patchwork_cli: the command line of every executable — CommandLine (CLI11, header-only,
# compiled here once), the option value parsers, the progress bar, the JSON output, and SIGINT
# and SIGTERM as a request to stop.
patchwork_add_library(cli
  SOURCES command_line.cpp option_values.cpp progress_bar.cpp stop_signals.cpp)
target_link_libraries(patchwork_cli PUBLIC patchwork_tile nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11)
