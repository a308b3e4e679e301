# Sanitizer builds (docs/operations.md, "Sanitizers"). The whole project, tests and programs
# included, is compiled and linked with the sanitizer; the Debian libraries it links (Open MPI,
# gRPC, RocksDB, Mesa) are not instrumented, which is why cmake/sanitizers/ holds suppressions, each
# with its reason.
#
#   -DTEXTILE_SANITIZE=address  ASan + UBSan + LSan; every UB report is fatal (-fno-sanitize-recover)
#   -DTEXTILE_SANITIZE=thread   TSan
#
# The runtime options and suppressions are compiled into every executable
# (__asan_default_options and friends, cmake/sanitizers/sanitizer_defaults.cc.in), so a test, a
# program a test starts under mpirun and a program run by hand all behave alike without any
# environment; ASAN_OPTIONS etc. still override them.
set(TEXTILE_SANITIZE "" CACHE STRING "Sanitizer build: address (ASan+UBSan) | thread (TSan) | empty")
set_property(CACHE TEXTILE_SANITIZE PROPERTY STRINGS "" address thread)

if(TEXTILE_SANITIZE STREQUAL "address")
  set(sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined)
elseif(TEXTILE_SANITIZE STREQUAL "thread")
  set(sanitize_flags -fsanitize=thread)
elseif(NOT TEXTILE_SANITIZE STREQUAL "")
  message(FATAL_ERROR "TEXTILE_SANITIZE must be address, thread or empty, not '${TEXTILE_SANITIZE}'")
endif()

# TEXTILE_FUZZ=ON (clang only; deploy/fuzz.sh): every object also gets libFuzzer's coverage
# instrumentation, and tests/fuzz builds libFuzzer executables (target `fuzzers`) instead of the
# corpus replay tests.
option(TEXTILE_FUZZ "Build the libFuzzer targets (clang; with TEXTILE_SANITIZE=address)" OFF)
if(TEXTILE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TEXTILE_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  list(APPEND sanitize_flags -fsanitize=fuzzer-no-link)
  add_custom_target(fuzzers)
endif()

if(sanitize_flags)
  # -O1 with line tables (-g1): readable stacks (function, file, line) at a tolerable speed (the
  # sanitizers' own recommendation is -O1 -g; -g1 keeps what a report prints and spares the
  # compile and link time of full debug information). gold links the ~150 sanitized executables
  # faster than ld.bfd (binutils, always there with gcc).
  add_compile_options(${sanitize_flags} -fno-omit-frame-pointer -g1 -O1)
  add_link_options(${sanitize_flags})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_link_options(-fuse-ld=gold)
    # Debian's GCC links with --as-needed except under -fsanitize (its specs: %{!fsanitize=*:
    # --as-needed}); without it every test NEEDs libgrpc++_reflection, whose descriptors then
    # clash with the tests' own reflection client (tests/testing/grpc_reflection_client.proto,
    # same package): "Symbol name grpc.reflection.v1alpha.ServerReflectionRequest conflicts" at
    # start-up. The sanitizer runtimes are linked --no-as-needed by the specs either way.
    add_link_options(LINKER:--as-needed)
  endif()
  set(dir ${CMAKE_CURRENT_LIST_DIR}/sanitizers)
  foreach(kind lsan ubsan tsan)
    file(READ ${dir}/${kind}.supp TEXTILE_${kind}_SUPPRESSIONS)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${dir}/${kind}.supp)
  endforeach()
  configure_file(${dir}/sanitizer_defaults.cc.in ${CMAKE_BINARY_DIR}/sanitizer_defaults.cc @ONLY)
  add_library(textile_sanitizer_defaults OBJECT ${CMAKE_BINARY_DIR}/sanitizer_defaults.cc)
  # Linked into every executable by the textile_add_* helpers.
  set(TEXTILE_SANITIZER_OBJECTS $<TARGET_OBJECTS:textile_sanitizer_defaults>)
  # The same for the programs that call MPI_Init (textile_add_executable(... MPI)): allocation
  # stacks unwound so that Open MPI's leaks can be suppressed (sanitizer_defaults.cc.in).
  add_library(textile_sanitizer_defaults_mpi OBJECT ${CMAKE_BINARY_DIR}/sanitizer_defaults.cc)
  target_compile_definitions(textile_sanitizer_defaults_mpi PRIVATE TEXTILE_SANITIZER_MPI)
  set(TEXTILE_SANITIZER_MPI_OBJECTS $<TARGET_OBJECTS:textile_sanitizer_defaults_mpi>)
  message(STATUS "textile: ${TEXTILE_SANITIZE} sanitizer build")
endif()
