# One helper per kind of target (after COLMAP's COLMAP_ADD_LIBRARY / COLMAP_ADD_TEST), so each
# module's CMakeLists.txt is a short list of sources and dependencies.
#
#   textile_add_library(NAME core SRCS a.cc b.cc DEPS opencv_core)  -> target textile_core,
#                                                                       alias textile::core
#   textile_add_executable(NAME textile-synth SRCS main.cc DEPS textile::synth)  -> bin/
#   textile_add_test(NAME npy_test SRCS npy_test.cc DEPS textile::core)  -> gtest + ctest
#   textile_add_benchmark(NAME ps_benchmark SRCS ps_benchmark.cc DEPS ...)  -> bin/, not a test

set(TEXTILE_WARNINGS -Wall -Wextra -Wno-unused-parameter)

function(textile_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(textile_${ARG_NAME} ${ARG_SRCS})
  add_library(textile::${ARG_NAME} ALIAS textile_${ARG_NAME})
  target_include_directories(textile_${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(textile_${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(textile_${ARG_NAME} PRIVATE ${TEXTILE_WARNINGS})
endfunction()

# MPI: the program calls MPI_Init (sanitizer builds then record full allocation stacks, see
# cmake/sanitizers/sanitizer_defaults.cc.in).
function(textile_add_executable)
  cmake_parse_arguments(ARG "MPI" "NAME" "SRCS;DEPS" ${ARGN})
  if(ARG_MPI)
    add_executable(${ARG_NAME} ${ARG_SRCS} ${TEXTILE_SANITIZER_MPI_OBJECTS})
  else()
    add_executable(${ARG_NAME} ${ARG_SRCS} ${TEXTILE_SANITIZER_OBJECTS})
  endif()
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  target_compile_options(${ARG_NAME} PRIVATE ${TEXTILE_WARNINGS})
endfunction()

# Tests run from the source tree's root so they can find ../shared (real data; tests skip without).
# Discovered test names and labels carry the module (the test folder's name, e.g. "photometric"),
# so `ctest -R photometric` or `ctest -L photometric` selects one module. Value-parameterised
# tests keep gtest's own names (NO_PRETTY_VALUES: ".../0" or a name generator's): the printed value
# of a struct parameter is its bytes, pointers included, so names would change with every build.
function(textile_add_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT;PREFIX" "SRCS;DEPS;LABELS" ${ARGN})
  get_filename_component(module ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  if(NOT ARG_PREFIX)
    set(ARG_PREFIX ${module})
  endif()
  if(NOT ARG_LABELS)
    # The folder (tests/query/tables: "tables").
    set(ARG_LABELS ${module})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  # Sanitizer builds run slower (ASan ~2-3x, TSan 5-15x: the sanitizers' own figures), so a
  # test's limit grows with them rather than a slow sanitized run being reported as a hang.
  if(TEXTILE_SANITIZE STREQUAL "address")
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 3")
  elseif(TEXTILE_SANITIZE STREQUAL "thread")
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 6")
  endif()
  add_executable(${ARG_NAME} ${ARG_SRCS} ${TEXTILE_SANITIZER_OBJECTS})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest textile_gtest_main GTest::gmock)
  target_compile_definitions(${ARG_NAME} PRIVATE
    TEXTILE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TEXTILE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_compile_options(${ARG_NAME} PRIVATE ${TEXTILE_WARNINGS})
  include(GoogleTest)
  # A test is skipped only when it says so and nothing failed (tests/testing/gtest_main.cc); the
  # later SKIP_REGULAR_EXPRESSION replaces gtest_discover_tests' own "[  SKIPPED ]".
  gtest_discover_tests(${ARG_NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TEST_PREFIX "${ARG_PREFIX}."
    NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
    SKIP_REGULAR_EXPRESSION "textile-tests: .+ skipped, none failed")
endfunction()

function(textile_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS} ${TEXTILE_SANITIZER_OBJECTS})
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_compile_definitions(${ARG_NAME} PRIVATE TEXTILE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# A libFuzzer target (tests/fuzz/NAME_fuzzer.cc defines LLVMFuzzerTestOneInput). In the fuzz build
# (TEXTILE_FUZZ=ON, clang: deploy/fuzz.sh) it is bin/fuzz/NAME_fuzzer, part of the target
# `fuzzers`; in every other build it is NAME_corpus_test, a test (label fuzz) that feeds each file
# of tests/fuzz/corpus/NAME/ through the same function once.
function(textile_add_fuzzer)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  if(TEXTILE_FUZZ)
    add_executable(${ARG_NAME}_fuzzer ${ARG_SRCS} ${TEXTILE_SANITIZER_OBJECTS})
    target_include_directories(${ARG_NAME}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
    target_link_libraries(${ARG_NAME}_fuzzer PRIVATE ${ARG_DEPS})
    target_link_options(${ARG_NAME}_fuzzer PRIVATE -fsanitize=fuzzer)
    set_target_properties(${ARG_NAME}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/fuzz)
    add_dependencies(fuzzers ${ARG_NAME}_fuzzer)
  else()
    textile_add_test(NAME ${ARG_NAME}_corpus_test PREFIX fuzz.${ARG_NAME} LABELS fuzz
      SRCS ${ARG_SRCS} ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus_replay_test.cc DEPS ${ARG_DEPS})
    target_compile_definitions(${ARG_NAME}_corpus_test PRIVATE
      TEXTILE_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus/${ARG_NAME}")
  endif()
endfunction()
