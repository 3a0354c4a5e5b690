# Helpers that give every layer the same shape: a static library facecap_<layer>, and tests
# registered with CTest as <layer>/<name> (DESIGN.md, Layout).

# Warnings and sanitizers apply to facecap's own targets only, never to dependencies.
function(facecap_target_defaults target)
  target_compile_options(${target} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-deprecated-enum-enum-conversion>)
  if(FACECAP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# facecap_library(<layer> SOURCES ... [DEPS ...])
function(facecap_library layer)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target facecap_${layer})
  add_library(${target} STATIC ${ARG_SOURCES})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${ARG_DEPS})
  facecap_target_defaults(${target})
endfunction()

# facecap_test(<layer> <name> [USES_GL] [USES_BROWSER] [SLOW] [DEPS ...] [DEFINES ...]): builds
# <name>.cc into a GoogleTest program and registers it as <layer>/<name>; nothing when the tests
# are not built (FACECAP_BUILD_TESTS=OFF), DEFINES included. Tests run from the build tree with
# FACECAP_SOURCE_DIR set, so they can find the repository's data files. SLOW: labelled `slow`, run
# by `make test` but not again under the sanitizers. USES_BROWSER: drives headless Chromium; such
# tests run one at a time, since two browsers on two cores starve each other's animation frames.
# USES_GL: the test renders through Mesa, whose
# llvmpipe JIT keeps allocations LeakSanitizer cannot attribute (no symbols, no frames), so leak
# checking is off for it; AddressSanitizer's other checks stay on.
function(facecap_test layer name)
  if(NOT FACECAP_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "USES_GL;USES_BROWSER;SLOW" "" "DEPS;DEFINES" ${ARGN})
  set(target ${layer}_${name})
  add_executable(${target} ${name}.cc)
  target_link_libraries(${target} PRIVATE facecap_${layer} ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE ${ARG_DEFINES})
  facecap_target_defaults(${target})
  add_test(NAME ${layer}/${name} COMMAND ${target})
  # Each test's own TMPDIR (std::filesystem::temp_directory_path honours it), so that the
  # folders tests write there never meet those of another test or of another build's run at
  # the same time.
  set(test_tmp ${CMAKE_BINARY_DIR}/test-tmp/${target})
  file(MAKE_DIRECTORY ${test_tmp})
  set_tests_properties(${layer}/${name} PROPERTIES
    ENVIRONMENT
    "FACECAP_SOURCE_DIR=${PROJECT_SOURCE_DIR};FACECAP_BINARY=$<TARGET_FILE:facecap>;TMPDIR=${test_tmp}")
  if(ARG_USES_BROWSER)
    set_tests_properties(${layer}/${name} PROPERTIES RESOURCE_LOCK chromium)
  endif()
  if(ARG_SLOW)
    set_tests_properties(${layer}/${name} PROPERTIES LABELS slow)
  endif()
  if(ARG_USES_GL)
    set_tests_properties(${layer}/${name} PROPERTIES
      ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append:,detect_leaks=0")
  endif()
endfunction()
