# The HTML report's viewer (formats/html_report.h): tools/view/viewer.js bundled with three.js by
# esbuild (npm packages from scripts/setup.sh's `npm ci`) into <build>/view/viewer_bundle.js, then
# compiled in as a string (embed.cmake writes <build>/view/viewer_bundle.cpp). The bundle is a build
# product, never committed. With -DQLOD_VIEWER=OFF, or without the npm packages (esbuild's own
# executable needs no node), the .cpp returns "" and the report says the viewer is unavailable.
# Sets QLOD_VIEWER_BUNDLE_CPP for the library's source list.
set(QLOD_VIEWER_DIR ${CMAKE_BINARY_DIR}/view)
set(QLOD_VIEWER_BUNDLE_CPP ${QLOD_VIEWER_DIR}/viewer_bundle.cpp)
file(MAKE_DIRECTORY ${QLOD_VIEWER_DIR})
set(_qlod_esbuild ${PROJECT_SOURCE_DIR}/node_modules/esbuild/bin/esbuild)
option(QLOD_VIEWER "Bundle the HTML report's three.js viewer (needs node_modules/esbuild and three)" ON)
if(QLOD_VIEWER AND EXISTS ${_qlod_esbuild} AND EXISTS ${PROJECT_SOURCE_DIR}/node_modules/three/package.json)
  message(STATUS "qlod: HTML report viewer bundled with ${_qlod_esbuild}")
  add_custom_command(
    OUTPUT ${QLOD_VIEWER_DIR}/viewer_bundle.js
    COMMAND ${_qlod_esbuild} ${PROJECT_SOURCE_DIR}/tools/view/viewer.js --bundle --format=iife
            --minify --target=es2020 --log-level=warning --outfile=${QLOD_VIEWER_DIR}/viewer_bundle.js
    DEPENDS ${PROJECT_SOURCE_DIR}/tools/view/viewer.js ${PROJECT_SOURCE_DIR}/package-lock.json
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "esbuild: bundling the report viewer")
  add_custom_command(
    OUTPUT ${QLOD_VIEWER_BUNDLE_CPP}
    COMMAND ${CMAKE_COMMAND} -DIN=${QLOD_VIEWER_DIR}/viewer_bundle.js -DOUT=${QLOD_VIEWER_BUNDLE_CPP}
            -P ${PROJECT_SOURCE_DIR}/tools/view/embed.cmake
    DEPENDS ${QLOD_VIEWER_DIR}/viewer_bundle.js ${PROJECT_SOURCE_DIR}/tools/view/embed.cmake
    COMMENT "embedding the report viewer")
else()
  message(STATUS "qlod: QLOD_VIEWER off or node_modules/{esbuild,three} not found: the HTML report has no viewer")
  execute_process(COMMAND ${CMAKE_COMMAND} -DOUT=${QLOD_VIEWER_BUNDLE_CPP} -P ${PROJECT_SOURCE_DIR}/tools/view/embed.cmake)
endif()
