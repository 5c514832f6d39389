# patchwork-viewer: GLFW + OpenGL (through libepoxy, in src/render) + Dear ImGui. Debian's
# libimgui-dev ships the GLFW and OpenGL3 backends as sources; they are compiled from there, not
# copied into this repository.
set(PATCHWORK_IMGUI_BACKEND_DIR /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
    "Dear ImGui's GLFW and OpenGL3 backend sources (Debian's libimgui-dev)")
add_library(imgui_backends STATIC ${PATCHWORK_IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp
                                  ${PATCHWORK_IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp)
target_include_directories(imgui_backends PUBLIC /usr/include/imgui/backends)
target_link_libraries(imgui_backends PUBLIC PkgConfig::IMGUI glfw)
target_compile_options(imgui_backends PRIVATE -w)
# (Not under the sanitizers even in scripts/sanitize.sh: Dear ImGui's bundled GL loader,
# Debian's imgui_impl_opengl3_loader.h, indexes one past its function table by design of its
# union; it is not our code to change.)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
patchwork_add_executable(patchwork-viewer viewer_main.cpp viewer_options.cpp window.cpp imgui_layer.cpp input.cpp camera.cpp
                         viewer_world.cpp panel.cpp frame_stats.cpp screenshot.cpp)
# No tbbmalloc_proxy: under it the viewer's resident memory climbed in steps over a 10-minute
# flight and kept each step (oneTBB's allocator seldom gives freed memory back, and the GL
# driver's allocations went through it too); with glibc's malloc it levels off about 200 MiB
# lower. The generator's scratch still comes from tbbmalloc itself (hence its huge-page mode).
target_link_libraries(patchwork-viewer PRIVATE patchwork_cli patchwork_render patchwork_cache patchwork_lod patchwork_scene imgui_backends glfw
                                               PkgConfig::STB TBB::tbbmalloc)
target_compile_definitions(patchwork-viewer PRIVATE PATCHWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Shaders are found next to the binary (or in the source tree, or $PATCHWORK_SHADER_DIR).
add_custom_command(TARGET patchwork-viewer POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/shaders $<TARGET_FILE_DIR:patchwork-viewer>/shaders)
