# One Catch2 executable per module folder under tests/ (tests mirror the source folders).
include(Catch)
add_library(tactile_test_main STATIC ${CMAKE_SOURCE_DIR}/tests/test_main.cpp)
target_link_libraries(tactile_test_main PUBLIC Catch2::Catch2)
target_include_directories(tactile_test_main PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(tactile_test_main PUBLIC
  TACTILE_SHARED_DATA="${TACTILE_SHARED_DATA}"
  TACTILE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TACTILE_BINARY_DIR="${CMAKE_BINARY_DIR}")

# tactile_test(NAME LIBS...): test_NAME from tests/NAME/*.cpp (nothing when the folder is empty).
# A test prints "TACTILE-SKIP:" (tests/support.h) when its data is absent; ctest reports a skip.
function(tactile_test name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${name}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(test_${name} ${srcs})
  target_compile_options(test_${name} PRIVATE ${TACTILE_WARNINGS})
  target_link_libraries(test_${name} PRIVATE tactile_test_main ${ARGN})
  # Many tests run the tactile binary (tests/support.h tactile_binary()).
  add_dependencies(test_${name} tactile)
  catch_discover_tests(test_${name} PROPERTIES SKIP_REGULAR_EXPRESSION "TACTILE-SKIP:"
    LABELS ${name} ${TACTILE_TEST_PROPERTIES_${name}})
endfunction()

tactile_test(core tactile_core)
tactile_test(io tactile_io tactile_humanoid tactile_core)
tactile_test(humanoid tactile_humanoid tactile_io tactile_core)
tactile_test(geometry tactile_geometry tactile_io tactile_core)
tactile_test(generator tactile_generator tactile_geometry tactile_humanoid tactile_io tactile_core)
tactile_test(render tactile_render tactile_generator tactile_io tactile_core)
tactile_test(canon tactile_canon tactile_humanoid tactile_io tactile_core)
tactile_test(penetration tactile_penetration tactile_geometry tactile_core)
tactile_test(contacts tactile_contacts tactile_generator tactile_io tactile_core)
tactile_test(metrics tactile_metrics tactile_generator tactile_io tactile_core)
if(TACTILE_WITH_TORCH)
  tactile_test(torch tactile_torch tactile_generator tactile_io tactile_core)
  tactile_test(network tactile_torch tactile_generator tactile_io tactile_core)
endif()
tactile_test(pipeline tactile_retarget tactile_generator tactile_io tactile_core)
# The viewer tests start xvfb-run: two at once race on its temporary directory ("problem while
# cleaning up temporary directory", exit 5), so they never run concurrently.
set(TACTILE_TEST_PROPERTIES_viewer RESOURCE_LOCK xvfb)
tactile_test(viewer tactile_viewer tactile_render tactile_generator tactile_io tactile_core)
# CLI tests run the built tactile binary (they need it built first).
tactile_test(app tactile_core nlohmann_json::nlohmann_json)
if(TARGET test_app)
  add_dependencies(test_app tactile)
endif()
