cmake_minimum_required(VERSION 3.25)
# The one version of the software (api/version.hpp.in): `pitwall --version`, /healthz, the
# metrics and openapi.yaml's info.version (checked by ctest openapi_lint) all say it.
project(pitwall VERSION 0.7.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PITWALL_BUILD_TESTS "Build the test suite" ON)
option(PITWALL_BUILD_BENCH "Build the benchmarks" ON)
# The service's own tests (tests/server, test_server) run under the sanitizers of the hardened
# build (scripts/test-hardened.sh); the ci preset, whose tests skip them, does not build them.
option(PITWALL_SERVER_TESTS "Build the service's tests (tests/server)" ON)
# CI's budget: the glue libraries (api, storage, server, cli: JSON, SQL, HTTP and the use cases'
# plumbing, no numerics) at -O1 in a Release build, a third less of their compile time; the
# engine keeps -O3. The release preset (what users and the benchmarks run) leaves it off.
option(PITWALL_GLUE_O1 "Compile api, storage, server and cli at -O1 in Release builds" OFF)
option(PITWALL_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(PITWALL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
# For the hardened preset, whose builds must stay short: libraries compiled without the
# sanitizers (they are still linked with them), and precompiled common headers.
set(PITWALL_SANITIZE_SKIP "" CACHE STRING "Libraries built without the sanitizers (;-list)")
option(PITWALL_PRECOMPILE_HEADERS "Precompile the common headers of api/, server/, cli/, tests" OFF)
# CI builds with warnings as errors (the ci preset); a user's build of a newer compiler, whose new
# warnings we have not met yet, still builds.
option(PITWALL_WERROR "Treat compiler warnings as errors" OFF)

include(GNUInstallDirs)

# Warnings (errors with PITWALL_WERROR) on our own code only; third-party headers come in as
# SYSTEM. Flags one compiler does not know are given to that compiler only.
add_library(pitwall_warnings INTERFACE)
target_compile_options(pitwall_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                  -Wno-sign-conversion
                                                  $<$<BOOL:${PITWALL_WERROR}>:-Werror>)
# -Wno-restrict: GCC 12 reports false -Wrestrict overlaps inside std::string concatenation at
# -O3 (GCC bug 105329, fixed in GCC 13); the warning is not about our code.
target_compile_options(pitwall_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
# __FILE__ (assertions, logging) relative to the repository: no source path in the binaries.
add_compile_options(-fmacro-prefix-map=${CMAKE_CURRENT_SOURCE_DIR}/=)
# Any report of the sanitizers ends the process (no "recoverable" undefined behaviour that a test
# run would print and pass over).
if(PITWALL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
# The fuzz targets need libFuzzer (clang's -fsanitize=fuzzer, Debian's libfuzzer-14-dev), and
# coverage feedback from every library they call, so all of our code is instrumented for it;
# binaries other than the fuzz targets link without libFuzzer and are unaffected.
if(PITWALL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PITWALL_FUZZ needs clang (libFuzzer): use the hardened preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)
find_package(fmt 9 REQUIRED)

# The repository root, and the shared public track files, which tests and benchmarks read in
# place (never copied into the repo).
set(PITWALL_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
set(PITWALL_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Shared data (paper, tracks)")
# Binaries of a build tree find the source tree's data/ and the shared data through these
# markers, each a path relative to the build directory (api/data_dir.hpp, docs/building.md):
# no absolute path is compiled in, and an installed binary uses <prefix>/share/pitwall instead.
file(RELATIVE_PATH pitwall_rel_data "${CMAKE_BINARY_DIR}" "${PITWALL_SOURCE_DIR}/data")
file(RELATIVE_PATH pitwall_rel_shared "${CMAKE_BINARY_DIR}" "${PITWALL_SHARED_DIR}")
file(CONFIGURE OUTPUT "${CMAKE_BINARY_DIR}/pitwall-data-dir" CONTENT "${pitwall_rel_data}\n")
file(CONFIGURE OUTPUT "${CMAKE_BINARY_DIR}/pitwall-shared-dir" CONTENT "${pitwall_rel_shared}\n")

add_subdirectory(engine)
add_subdirectory(storage)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(cli)
if(PITWALL_GLUE_O1)
  foreach(glue pitwall_api pitwall_storage pitwall_server pitwall_cli pitwall)
    target_compile_options(${glue} PRIVATE $<$<CONFIG:Release>:-O1>)
  endforeach()
endif()

if(PITWALL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PITWALL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# -fno-sanitize=all comes after the directory's -fsanitize flags and so wins.
foreach(target IN LISTS PITWALL_SANITIZE_SKIP)
  target_compile_options(${target} PRIVATE -fno-sanitize=all)
endforeach()
if(PITWALL_PRECOMPILE_HEADERS)
  # Eigen first: httplib.h pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
  set(pitwall_pch <Eigen/Dense> <nlohmann/json.hpp> <algorithm> <filesystem> <functional> <map>
                  <memory> <optional> <set> <sstream> <string> <vector>)
  set(pitwall_http_pch_targets pitwall_server)
  if(PITWALL_BUILD_TESTS)
    get_property(test_targets DIRECTORY tests PROPERTY BUILDSYSTEM_TARGETS)
    list(FILTER test_targets INCLUDE REGEX "^test_")
    list(APPEND pitwall_http_pch_targets ${test_targets})
  endif()
  if(PITWALL_FUZZ)
    list(APPEND pitwall_http_pch_targets fuzz_requests)
  endif()
  foreach(target pitwall_api pitwall_cli)
    target_precompile_headers(${target} PRIVATE ${pitwall_pch})
  endforeach()
  foreach(target IN LISTS pitwall_http_pch_targets)
    target_precompile_headers(${target} PRIVATE ${pitwall_pch} <httplib.h>)
  endforeach()
endif()
if(PITWALL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The installed tree mirrors the repository's layout under <prefix>/share/pitwall: data/, the
# dashboard's files (served at run time by `pitwall serve`) and openapi.yaml (GET /openapi.yaml).
install(TARGETS pitwall RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(pitwall_share "${CMAKE_INSTALL_DATADIR}/pitwall")
install(DIRECTORY data/ DESTINATION ${pitwall_share}/data)
install(DIRECTORY server/dashboard/ DESTINATION ${pitwall_share}/server/dashboard)
install(FILES openapi.yaml DESTINATION ${pitwall_share})
