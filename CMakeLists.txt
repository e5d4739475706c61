cmake_minimum_required(VERSION 3.25)
project(qlod VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(QLOD_WERROR "Treat warnings as errors (CI)" OFF)
option(QLOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QLOD_BUILD_TESTS "Build the Catch2 test suite" ON)
option(QLOD_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(QLOD_FUZZ "Build the libFuzzer targets in fuzz/ (clang, with QLOD_SANITIZE)" OFF)

find_package(draco REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(FastFloat REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(qlod_warnings INTERFACE)
target_compile_options(qlod_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter $<$<BOOL:${QLOD_WERROR}>:-Werror>)
if(QLOD_SANITIZE)
  target_compile_options(qlod_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(qlod_warnings INTERFACE -fsanitize=address,undefined)
endif()

include(tools/view/viewer.cmake)  # QLOD_VIEWER_BUNDLE_CPP: the HTML report's viewer

# The library: the store and the algorithms (src/), readers and writers (formats/).
add_library(qlod
  src/column.cpp
  src/store.cpp
  src/ops.cpp
  src/link_condition.cpp
  src/polychord_collapse.cpp
  src/feature_curves.cpp
  src/quad_collapse.cpp
  src/doublet_collapse.cpp
  src/feature_turn_collapse.cpp
  src/doublet_loss.cpp
  src/merge_deviation.cpp
  src/edge_rotate.cpp
  src/vertex_rotate.cpp
  src/valence_improve.cpp
  src/rotation_deviation.cpp
  src/fixtures.cpp
  src/indexed_heap.cpp
  src/tournament_queue.cpp
  src/quadric.cpp
  src/priority.cpp
  src/simplify.cpp
  src/lod.cpp
  src/metrics.cpp
  src/hausdorff.cpp
  src/stats_json.cpp
  src/memory_budget.cpp
  src/build_store.cpp
  src/validate.cpp
  src/catmull_clark.cpp
  src/closest_point.cpp
  src/smooth.cpp
  src/remesh.cpp
  src/tri_decimate.cpp
  src/demo_model.cpp
  src/api.cpp
  src/block_simplify.cpp
  src/global_polychord.cpp
  src/scratch_dir.cpp
  src/scratch_soup.cpp
  src/external_sort.cpp
  src/morton_order.cpp
  src/ply_stream.cpp
  src/stream_ingest.cpp
  formats/gltf.cpp
  formats/gltf_level_mesh.cpp
  formats/gltf_materials.cpp
  formats/gltf_write.cpp
  formats/gltf_store_level.cpp
  formats/line_reader.cpp
  formats/atomic_file.cpp
  formats/mesh_io.cpp
  formats/obj.cpp
  formats/ply.cpp
  formats/ply_header.cpp
  formats/off.cpp
  formats/gltf_lods.cpp
  formats/html_report.cpp
  src/pair_triangles.cpp
  ${QLOD_VIEWER_BUNDLE_CPP}
)
target_include_directories(qlod PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/formats> $<INSTALL_INTERFACE:include>)
target_compile_definitions(qlod PRIVATE QLOD_LIBRARY_VERSION="${PROJECT_VERSION}")
target_link_libraries(qlod
  PUBLIC Eigen3::Eigen spdlog::spdlog TBB::tbb
  PRIVATE $<BUILD_INTERFACE:qlod_warnings> draco::draco FastFloat::fast_float nlohmann_json::nlohmann_json)
target_include_directories(qlod PRIVATE /usr/include/stb)
add_library(qlod::qlod ALIAS qlod)

# The command line.
add_executable(qlod_cli
  tools/main.cpp
  tools/cmd_stats.cpp
  tools/cmd_demo.cpp
  tools/cmd_build.cpp
  tools/feature_options.cpp
  tools/cmd_remesh.cpp
  tools/cmd_build_ooc.cpp
  tools/cmd_view.cpp
  tools/logging.cpp
  tools/progress.cpp
  tools/units.cpp
)
set_target_properties(qlod_cli PROPERTIES OUTPUT_NAME qlod)
target_compile_definitions(qlod_cli PRIVATE QLOD_VERSION="${PROJECT_VERSION}")
target_link_libraries(qlod_cli PRIVATE qlod qlod_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)

# Install: the library, its one public header as <qlod/qlod.h>, the qlod binary, and a CMake package
# (find_package(qlod) gives qlod::qlod; cmake/qlodConfig.cmake.in finds the dependencies it links).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS qlod EXPORT qlodTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS qlod_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES src/qlod.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/qlod)
install(EXPORT qlodTargets NAMESPACE qlod:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/qlod)
configure_package_config_file(cmake/qlodConfig.cmake.in ${CMAKE_BINARY_DIR}/qlodConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/qlod)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/qlodConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/qlodConfig.cmake ${CMAKE_BINARY_DIR}/qlodConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/qlod)

if(QLOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QLOD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(QLOD_FUZZ)
  add_subdirectory(fuzz)
endif()
