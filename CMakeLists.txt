cmake_minimum_required(VERSION 3.25)
project(textile VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(TEXTILE_NATIVE "Optimise for the build machine's CPU" OFF)
if(TEXTILE_NATIVE)
  add_compile_options(-march=native)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(TextileHelpers)
# TEXTILE_SANITIZE=address (AddressSanitizer + UndefinedBehaviorSanitizer, LeakSanitizer on) or
# thread (ThreadSanitizer); deploy/test.sh --sanitize address|thread builds and runs the suite so.
include(TextileSanitizers)

# The stack (docs/design.md): every package is a Debian 12 package; nothing is downloaded.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
# FFTW ships pkg-config files but no CMake config.
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3 fftw3f)
# XXH3 content hashes (libxxhash-dev: pkg-config file, no CMake config).
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# Whole-buffer inflate of the captures' PNGs (libdeflate-dev: pkg-config file, no CMake config).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_library(FFTW3_MPI_LIBRARY NAMES fftw3_mpi REQUIRED)
find_library(FFTW3_THREADS_LIBRARY NAMES fftw3_threads REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)  # certificate checks of textile::serving; the tests make certificates with its CLI
find_package(RocksDB CONFIG REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
find_package(PNG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
# Prometheus metrics (prometheus-cpp-dev) and the HTTP faces: /metrics and textile-web
# (libcpp-httplib-dev: a pkg-config file, no CMake config).
find_package(prometheus-cpp CONFIG REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(textile_fftw INTERFACE)
target_link_libraries(textile_fftw INTERFACE PkgConfig::FFTW3 ${FFTW3_THREADS_LIBRARY})
add_library(textile::fftw ALIAS textile_fftw)
add_library(textile_fftw_mpi INTERFACE)
target_link_libraries(textile_fftw_mpi INTERFACE ${FFTW3_MPI_LIBRARY} textile_fftw MPI::MPI_CXX)
add_library(textile::fftw_mpi ALIAS textile_fftw_mpi)

enable_testing()

foreach(dir proto indexer query render tests)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
