cmake_minimum_required(VERSION 3.25)
project(pitwall VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PITWALL_BUILD_TESTS "Build the test suite" ON)
option(PITWALL_BUILD_BENCH "Build the benchmarks" ON)
option(PITWALL_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

# Warnings are errors on our own code only; third-party headers come in as SYSTEM.
add_library(pitwall_warnings INTERFACE)
# -Wno-restrict: GCC 12 reports false -Wrestrict overlaps inside std::string concatenation at
# -O3 (GCC bug 105329, fixed in GCC 13); the warning is not about our code.
target_compile_options(pitwall_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                  -Wno-sign-conversion -Wno-restrict -Werror)
if(PITWALL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)

# The repository root, so that tools find data/ from any build directory, and the shared
# public track files, which tests and benchmarks read in place (never copied into the repo).
set(PITWALL_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
set(PITWALL_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Shared data (paper, tracks)")

add_subdirectory(engine)
add_subdirectory(storage)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(cli)

if(PITWALL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PITWALL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
