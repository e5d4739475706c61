find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(qlod_tests
  main.cpp
  test_column.cpp
  test_obj.cpp
  test_ply.cpp
  test_off.cpp
  test_bad_input.cpp
  test_roundtrip.cpp
  test_polychord.cpp
  test_quad_collapse.cpp
  test_doublet.cpp
  test_doublet_loss.cpp
  test_merge_deviation.cpp
  test_rotate.cpp
  test_ops_corpus.cpp
  test_feature_turn.cpp
  test_features.cpp
  test_link_condition.cpp
  test_heap.cpp
  test_tournament_queue.cpp
  test_scratch_map.cpp
  test_id_map.cpp
  test_quadric.cpp
  test_priority.cpp
  test_simplify.cpp
  test_build_cli.cpp
  test_store.cpp
  test_corpus.cpp
  test_corpus_lod.cpp
  test_memory_budget.cpp
  test_block_simplify.cpp
  test_global_polychord.cpp
  test_ooc_cli.cpp
  test_catmull_clark.cpp
  test_demo.cpp
  test_metrics.cpp
  test_hausdorff.cpp
  test_stats_cli.cpp
  test_cli.cpp
  test_api.cpp
  test_gltf_read.cpp
  test_gltf_write.cpp
  test_build_gltf_cli.cpp
  test_clients.cpp
  test_malformed.cpp
  test_faults.cpp
  test_determinism.cpp
  test_smooth.cpp
  test_remesh.cpp
  test_tri_decimate.cpp
  test_stream_ingest.cpp
  test_view.cpp
)
target_link_libraries(qlod_tests PRIVATE qlod qlod_warnings Catch2::Catch2 nlohmann_json::nlohmann_json)
target_link_libraries(qlod_tests PRIVATE draco::draco)  # test_gltf_*: Draco's encoder and decoder
target_compile_definitions(qlod_tests PRIVATE
  QLOD_DEFAULT_MODELS="${PROJECT_SOURCE_DIR}/../shared/models"
  QLOD_BINARY="$<TARGET_FILE:qlod_cli>")
add_dependencies(qlod_tests qlod_cli)
catch_discover_tests(qlod_tests PROPERTIES TIMEOUT 900)

# The README's library example, built against `cmake --install` of this tree (tests/install_example).
add_test(NAME install_example
  COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/install_example
          -DREADME=${PROJECT_SOURCE_DIR}/README.md -DWORK=${CMAKE_BINARY_DIR}/install-example -DSANITIZE=${QLOD_SANITIZE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_example/run.cmake)
set_tests_properties(install_example PROPERTIES TIMEOUT 600)
