# libFuzzer targets (scripts/fuzz.sh builds and runs them). Needs clang: the library is compiled with
# coverage instrumentation (-fsanitize=fuzzer-no-link) on top of QLOD_SANITIZE's ASan + UBSan, and
# each target links libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "QLOD_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
endif()
if(NOT QLOD_SANITIZE)
  message(FATAL_ERROR "QLOD_FUZZ needs QLOD_SANITIZE=ON (the fuzzers look for ASan/UBSan reports)")
endif()

target_compile_options(qlod PRIVATE -fsanitize=fuzzer-no-link)

foreach(name fuzz_obj fuzz_ply fuzz_off fuzz_gltf fuzz_simplify)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE qlod qlod_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
