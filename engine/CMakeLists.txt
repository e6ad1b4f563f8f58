# Engine modules, one static library each (see the header at the top of each module).
tactile_module(tactile_core engine/core Eigen3::Eigen Threads::Threads)
tactile_module(tactile_io engine/io tactile_core tactile_humanoid TinyGLTF::TinyGLTF
  nlohmann_json::nlohmann_json)
tactile_module(tactile_humanoid engine/humanoid tactile_core nlohmann_json::nlohmann_json)
tactile_module(tactile_geometry engine/geometry tactile_core embree)
tactile_module(tactile_generator engine/generator tactile_humanoid tactile_io tactile_geometry
  tactile_core nlohmann_json::nlohmann_json)
tactile_module(tactile_render engine/render tactile_core PkgConfig::OSMESA PkgConfig::STB glm::glm
  ${CMAKE_DL_LIBS})
# The GLSL in shaders/ is embedded into the render library at build time (shaders/embed.cmake).
file(GLOB tactile_shader_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.vert
  ${CMAKE_SOURCE_DIR}/shaders/*.frag)
set(tactile_shader_header ${CMAKE_BINARY_DIR}/generated/engine/render/shaders_embedded.h)
add_custom_command(OUTPUT ${tactile_shader_header}
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_SOURCE_DIR}/shaders -DOUT=${tactile_shader_header}
    -P ${CMAKE_SOURCE_DIR}/shaders/embed.cmake
  DEPENDS ${tactile_shader_files} ${CMAKE_SOURCE_DIR}/shaders/embed.cmake
  COMMENT "Embedding shaders/*.vert, *.frag")
target_sources(tactile_render PRIVATE ${tactile_shader_header})
target_include_directories(tactile_render PRIVATE ${CMAKE_BINARY_DIR}/generated)
