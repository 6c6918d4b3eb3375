include(GoogleTest)

# The one way tests run the pitwall binary and capture what it prints (tests/support/run_cli.hpp).
add_library(pitwall_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/run_cli.cpp)
target_include_directories(pitwall_test_support PUBLIC ${PITWALL_SOURCE_DIR})
target_compile_definitions(pitwall_test_support PRIVATE PITWALL_CLI_PATH="$<TARGET_FILE:pitwall>")
target_link_libraries(pitwall_test_support PRIVATE pitwall_warnings)
add_dependencies(pitwall_test_support pitwall)

# One test executable per folder of tests/, discovered by ctest test by test.
# Tests find the repository's data/ and the shared public track files through these macros.
function(pitwall_test_dir dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target test_${dir})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE pitwall_cli pitwall_api pitwall_engine GTest::gtest
                        GTest::gtest_main pitwall_warnings)
  target_compile_definitions(${target} PRIVATE
    PITWALL_SOURCE_DIR="${PITWALL_SOURCE_DIR}"
    PITWALL_SHARED_DIR="${PITWALL_SHARED_DIR}"
    PITWALL_CLI_PATH="$<TARGET_FILE:pitwall>")
  add_dependencies(${target} pitwall)
  if(dir IN_LIST PITWALL_TESTS_RUNNING_THE_CLI)
    target_link_libraries(${target} PRIVATE pitwall_test_support)
  endif()
  # Each test carries its folder as a label: `ctest -L server` runs the tests of tests/server.
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${dir})
endfunction()

# The test folders whose tests run the pitwall binary.
set(PITWALL_TESTS_RUNNING_THE_CLI track qss map cli lap_cli race_api)
foreach(dir model track qss lap api storage cli map race mapbuild lap_cli race_api server ident)
  pitwall_test_dir(${dir})
endforeach()

# Formatting is part of the quality bar: every C++ file must match .clang-format.
add_test(NAME clang_format COMMAND ${PITWALL_SOURCE_DIR}/scripts/check-format.sh)

# The REST API against its contract: tests/openapi/conformance.py lints openapi.yaml
# and validates every response of a live `pitwall serve` against it. Plans, sweeps and MPC
# sessions run on synthetic lap-time maps written by openapi_synthetic_map (a real map build
# takes hours). Needs Debian's python3-yaml and python3-jsonschema.
add_executable(openapi_synthetic_map ${CMAKE_CURRENT_SOURCE_DIR}/openapi/synthetic_map.cpp)
target_link_libraries(openapi_synthetic_map PRIVATE pitwall_api pitwall_engine pitwall_warnings)
add_test(NAME openapi_lint
         COMMAND /usr/bin/python3 ${PITWALL_SOURCE_DIR}/tests/openapi/conformance.py --lint-only
                 --spec ${PITWALL_SOURCE_DIR}/openapi.yaml)
add_test(NAME openapi_conformance
         COMMAND /usr/bin/python3 ${PITWALL_SOURCE_DIR}/tests/openapi/conformance.py
                 --pitwall $<TARGET_FILE:pitwall> --spec ${PITWALL_SOURCE_DIR}/openapi.yaml
                 --synthetic-map $<TARGET_FILE:openapi_synthetic_map>)
set_tests_properties(openapi_lint PROPERTIES TIMEOUT 60)
set_tests_properties(openapi_conformance PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# Hostile clients against the real binary (docs/service.md, "Hostile-client suite"): reproducers
# of known attacks, mutations of every request example of openapi.yaml in three identical passes
# (RSS must not grow), and a slow-client flood while /healthz is probed. It opens 200 loopback
# connections and times /healthz, so it runs alone. Needs Debian's python3-yaml (and
# python3-jsonschema, which tests/openapi/conformance.py, imported for its functions, needs).
add_test(NAME service_hostile
         COMMAND /usr/bin/python3 ${PITWALL_SOURCE_DIR}/tests/service/hostile.py
                 --pitwall $<TARGET_FILE:pitwall> --spec ${PITWALL_SOURCE_DIR}/openapi.yaml
                 --synthetic-map $<TARGET_FILE:openapi_synthetic_map>)
set_tests_properties(service_hostile PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS service)

# The dashboard in a real browser: starts `pitwall serve` on loopback with synthetic maps
# and drives Debian's chromium with playwright-core. Needs scripts/install-dashboard.sh (run by
# scripts/install-deps.sh) and the chromium package; FAILS (never skips) without them.
# Screenshots: <build>/dashboard-screenshots/.
add_test(NAME dashboard_e2e
         COMMAND node ${PITWALL_SOURCE_DIR}/tests/dashboard/e2e.mjs --pitwall $<TARGET_FILE:pitwall>
                 --synthetic-map $<TARGET_FILE:openapi_synthetic_map>
                 --out ${CMAKE_BINARY_DIR}/dashboard-screenshots)
set_tests_properties(dashboard_e2e PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
