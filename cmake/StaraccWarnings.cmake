# SPDX-License-Identifier: Apache-2.0
# One place for the project's compiler settings; every target calls
# staracc_target_settings() so that warnings and sanitizers are uniform.
function(staracc_target_settings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
  if(STARACC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

if(STARACC_FUZZ AND NOT STARACC_SANITIZE)
  message(FATAL_ERROR "STARACC_FUZZ needs STARACC_SANITIZE: the fuzz targets run under ASan + UBSan")
endif()
if(STARACC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer's coverage (STARACC_FUZZ, clang) in the libraries and the fuzz targets
# only: the tests of the same build link them without it, the sanitizers' runtime
# answering the coverage hooks.
function(staracc_fuzz_coverage target)
  if(STARACC_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# A module is one static library with an alias staracc::<name>, its public headers
# under lib/<name>/include/staracc/<name>/; a module of plain types without SOURCES is
# an interface library of its headers alone.
function(staracc_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT M_SOURCES)
    add_library(staracc_${name} INTERFACE)
    add_library(staracc::${name} ALIAS staracc_${name})
    target_include_directories(staracc_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(staracc_${name} INTERFACE ${M_PUBLIC_DEPS})
    return()
  endif()
  add_library(staracc_${name} STATIC ${M_SOURCES})
  add_library(staracc::${name} ALIAS staracc_${name})
  target_include_directories(staracc_${name} PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(staracc_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  staracc_target_settings(staracc_${name})
  staracc_fuzz_coverage(staracc_${name})
endfunction()

# One GoogleTest executable per module, its cases registered with CTest.
function(staracc_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(test_${name} ${T_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  staracc_target_settings(test_${name})
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

# Compiles a text file of the source tree into a library, as
#   const std::string& <function>();  in namespace <namespace>, declared in <header>,
# so that the binary needs no path to the source tree at run time. An edit of the file
# regenerates <out_cpp>.
function(staracc_embed_text out_cpp text_file header namespace function)
  file(READ ${text_file} text)
  file(RELATIVE_PATH source ${PROJECT_SOURCE_DIR} ${text_file})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${text_file})
  file(CONFIGURE OUTPUT ${out_cpp} @ONLY CONTENT
"// Generated from @source@ by staracc_embed_text (cmake/); do not edit.
#include \"@header@\"
namespace @namespace@ {
const std::string& @function@() {
  static const std::string text = R\"staracc_text(@text@)staracc_text\";
  return text;
}
}  // namespace @namespace@
")
endfunction()
