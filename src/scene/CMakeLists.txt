# patchwork::scene: what a scene is written as — the procedural models, OBJ/MTL, STL, scene.json,
# binary glTF (scene.glb, and the per-tile GLB that 3D Tiles serves), PNG heightmaps, and files
# written under a temporary name. No OpenVDB: scene.glb takes its cloud meshes from the caller.
patchwork_add_library(scene
  SOURCES
    models.cpp atomic_file.cpp color_space.cpp obj.cpp image_heightfield.cpp stl.cpp scene_file.cpp
    glb_builder.cpp glb_writer.cpp gltf_scene.cpp tile_glb.cpp tile_compression.cpp
  PUBLIC_HEADERS
    models.hpp atomic_file.hpp color_space.hpp obj.hpp stl.hpp scene_file.hpp gltf_scene.hpp tile_glb.hpp)
target_link_libraries(patchwork_scene
  PUBLIC patchwork_tile
  PRIVATE PkgConfig::STB TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)
