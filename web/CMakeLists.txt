# SPDX-License-Identifier: Apache-2.0
# The operator console (docs/console.md). Its JavaScript dependencies come from npm by
# the committed lockfile (npm ci into the build tree: the source tree stays clean), the
# sources are bundled and minified by esbuild, and the bundle is compiled into the
# executable with its gzip form and ETag (cmake/EmbedAssets.cmake): the daemon serves
# the console from any place it is copied to, and nothing is fetched at run time.
find_program(NPM npm)
find_program(GZIP gzip)
if(NOT NPM OR NOT GZIP)
  message(FATAL_ERROR "the console needs npm and gzip: run deploy/install-deps.sh")
endif()

set(web_build ${CMAKE_CURRENT_BINARY_DIR})
set(node_modules_stamp ${web_build}/node_modules/.package-lock.json)
add_custom_command(
  OUTPUT ${node_modules_stamp}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${web_build}
  # Installs exactly the lockfile's versions (their integrity checked); no install
  # script runs: esbuild's binary comes as its own package.
  COMMAND ${NPM} ci --prefix ${web_build} --no-audit --no-fund --ignore-scripts --loglevel=error
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "npm ci: the console's dependencies, as the lockfile gives them"
  VERBATIM)

file(GLOB console_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
set(dist ${web_build}/dist)
add_custom_command(
  OUTPUT ${dist}/app.js ${dist}/app.css ${dist}/index.html
  COMMAND ${CMAKE_COMMAND} -E make_directory ${dist}
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${web_build}/node_modules
          ${web_build}/node_modules/.bin/esbuild ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js
          --bundle --minify --format=iife --target=es2020 --legal-comments=none
          --outfile=${dist}/app.js --log-level=warning
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/src/index.html ${dist}/index.html
  DEPENDS ${node_modules_stamp} ${console_sources}
  COMMENT "esbuild: bundling the console"
  VERBATIM)

set(assets_cpp ${web_build}/console_assets.cpp)
add_custom_command(
  OUTPUT ${assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${assets_cpp} -DDIST=${dist} -DGZIP=${GZIP}
          -DFILES=index.html,app.js,app.css -P ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  DEPENDS ${dist}/app.js ${dist}/app.css ${dist}/index.html ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  COMMENT "Compiling the console's assets in"
  VERBATIM)

add_library(staracc_console_assets STATIC ${assets_cpp})
add_library(staracc::console_assets ALIAS staracc_console_assets)
target_include_directories(staracc_console_assets PUBLIC ${PROJECT_SOURCE_DIR}/lib/api/src)
target_compile_features(staracc_console_assets PUBLIC cxx_std_20)
