find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(qlod_tests
  main.cpp
  test_column.cpp
  test_heap.cpp
  test_quadric.cpp
  test_priority.cpp
  test_store.cpp
  test_catmull_clark.cpp
)
target_link_libraries(qlod_tests PRIVATE qlod qlod_warnings Catch2::Catch2 nlohmann_json::nlohmann_json)
target_compile_definitions(qlod_tests PRIVATE
  QLOD_DEFAULT_MODELS="${PROJECT_SOURCE_DIR}/../shared/models"
  QLOD_BINARY="$<TARGET_FILE:qlod_cli>")
add_dependencies(qlod_tests qlod_cli)
catch_discover_tests(qlod_tests PROPERTIES TIMEOUT 900)
