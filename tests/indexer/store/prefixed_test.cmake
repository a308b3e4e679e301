# textile_add_test with a ctest name prefix ("store." / "index."), so `ctest -R 'store|index'`
# selects this module's tests; otherwise the same as TextileHelpers' textile_add_test.
function(textile_add_prefixed_test)
  cmake_parse_arguments(ARG "" "NAME;PREFIX;TIMEOUT" "SRCS;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${ARG_NAME} PRIVATE
    TEXTILE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TEXTILE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_compile_options(${ARG_NAME} PRIVATE ${TEXTILE_WARNINGS})
  include(GoogleTest)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${ARG_NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TEST_PREFIX "${ARG_PREFIX}."
    DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()
