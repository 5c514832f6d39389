# patchwork_cli: the command line of every executable — CommandLine (CLI11, header-only,
# compiled here once), the option value parsers, the progress bar and the JSON output.
patchwork_add_library(cli
  SOURCES command_line.cpp option_values.cpp progress_bar.cpp)
target_link_libraries(patchwork_cli PUBLIC patchwork_tile nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11)
