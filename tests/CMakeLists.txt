include(GoogleTest)

# The one way tests run the pitwall binary and capture what it prints (tests/support/run_cli.hpp).
add_library(pitwall_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/run_cli.cpp)
target_include_directories(pitwall_test_support PUBLIC ${PITWALL_SOURCE_DIR})
target_compile_definitions(pitwall_test_support PRIVATE PITWALL_CLI_PATH="$<TARGET_FILE:pitwall>")
target_link_libraries(pitwall_test_support PRIVATE pitwall_warnings)
add_dependencies(pitwall_test_support pitwall)

# Test groups. The folders of tests/ mirror the source tree (engine/<module>, api, cli, storage,
# server); a group is one executable, test_<group>, whose tests ctest discovers one by one and
# labels <group> (`ctest -L server` runs the tests of tests/server). A group's files are the
# ones its patterns (relative to tests/) match that no group before it took, so `api` and `cli`,
# listed after the groups with files in their folders, take the rest of them. RUNS_CLI links
# tests/support/run_cli for the groups whose tests run the pitwall binary. Tests find the
# repository's data/, the shared public files and the binary through the macros below.
set(pitwall_grouped_test_sources "")
function(pitwall_test_group group)
  cmake_parse_arguments(PARSE_ARGV 1 arg "RUNS_CLI" "" "FILES")
  set(sources "")
  foreach(pattern IN LISTS arg_FILES)
    file(GLOB matched CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${pattern})
    list(APPEND sources ${matched})
  endforeach()
  foreach(taken IN LISTS pitwall_grouped_test_sources)
    list(REMOVE_ITEM sources ${taken})
  endforeach()
  if(NOT sources)
    message(FATAL_ERROR "test group ${group}: no files match ${arg_FILES}")
  endif()
  set(pitwall_grouped_test_sources ${pitwall_grouped_test_sources} ${sources} PARENT_SCOPE)
  set(target test_${group})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE pitwall_cli pitwall_api pitwall_engine GTest::gtest
                        GTest::gtest_main pitwall_warnings)
  if(arg_RUNS_CLI)
    target_link_libraries(${target} PRIVATE pitwall_test_support)
  endif()
  target_compile_definitions(${target} PRIVATE
    PITWALL_SOURCE_DIR="${PITWALL_SOURCE_DIR}"
    PITWALL_SHARED_DIR="${PITWALL_SHARED_DIR}"
    PITWALL_CLI_PATH="$<TARGET_FILE:pitwall>")
  add_dependencies(${target} pitwall)
  # The code under test is the libraries and the binary, optimised as the build type says; the
  # tests' own code is compiled at -O1, a fifth less compile time for the largest part of the
  # build, while the tests spend their time in the libraries (docs/building.md).
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${group})
endfunction()

pitwall_test_group(model FILES engine/model/*.cpp)
pitwall_test_group(track RUNS_CLI FILES engine/track/*.cpp)
pitwall_test_group(qss RUNS_CLI FILES engine/qss/*.cpp api/lap_use_case_test.cpp)
pitwall_test_group(lap FILES engine/lap/*.cpp)
pitwall_test_group(map RUNS_CLI FILES engine/map/*.cpp)
pitwall_test_group(race FILES engine/race/*.cpp engine/race_direct/*.cpp)
pitwall_test_group(ident FILES engine/ident/*.cpp)
pitwall_test_group(mapbuild FILES api/map_build_test.cpp api/map_adaptive_build_test.cpp
                   api/map_adaptive_worker_test.cpp)
pitwall_test_group(lap_cli RUNS_CLI FILES cli/lap_cli_test.cpp cli/lines_cli_test.cpp
                   api/svg_plot_test.cpp)
pitwall_test_group(race_api RUNS_CLI FILES api/race_*_test.cpp cli/race_cli_test.cpp)
pitwall_test_group(api FILES api/*.cpp)
pitwall_test_group(cli RUNS_CLI FILES cli/*.cpp)
pitwall_test_group(storage FILES storage/*.cpp)
if(PITWALL_SERVER_TESTS)
  pitwall_test_group(server FILES server/*.cpp)
endif()

# Formatting is part of the quality bar: every C++ file must match .clang-format.
add_test(NAME clang_format COMMAND ${PITWALL_SOURCE_DIR}/scripts/check-format.sh)

# The CLI's CSV as pandas.read_csv reads it, checked with Python's csv module: one table per
# command, a header, the same fields in every row, no comments (tests/cli/csv_output.py); and the
# table format within 120 characters. Runs each command with tables once, on the shipped maps.
add_test(NAME cli_csv_output
         COMMAND /usr/bin/python3 ${PITWALL_SOURCE_DIR}/tests/cli/csv_output.py
                 --pitwall $<TARGET_FILE:pitwall> --shared ${PITWALL_SHARED_DIR}
                 --source ${PITWALL_SOURCE_DIR})
set_tests_properties(cli_csv_output PROPERTIES TIMEOUT 120 LABELS cli)

# The installed tree (docs/building.md): installed, moved, and run from elsewhere with no setting,
# it finds its data, dashboard and openapi.yaml; no path of the checkout is compiled in.
add_test(NAME install_tree COMMAND ${PITWALL_SOURCE_DIR}/scripts/check-install.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_tree PROPERTIES TIMEOUT 300)

# The REST API against its contract: tests/openapi/conformance.py lints openapi.yaml
# and validates every response of a live `pitwall serve` against it. Plans, sweeps and MPC
# sessions run on synthetic lap-time maps written by openapi_synthetic_map (a real map build
# takes hours). Needs Debian's python3-yaml and python3-jsonschema.
add_executable(openapi_synthetic_map ${CMAKE_CURRENT_SOURCE_DIR}/openapi/synthetic_map.cpp)
target_link_libraries(openapi_synthetic_map PRIVATE pitwall_api pitwall_engine pitwall_warnings)
add_test(NAME openapi_lint
         COMMAND /usr/bin/python3 ${PITWALL_SOURCE_DIR}/tests/openapi/conformance.py --lint-only
                 --spec ${PITWALL_SOURCE_DIR}/openapi.yaml --version ${PROJECT_VERSION})
add_test(NAME openapi_conformance
         COMMAND /usr/bin/python3 ${PITWALL_SOURCE_DIR}/tests/openapi/conformance.py
                 --pitwall $<TARGET_FILE:pitwall> --spec ${PITWALL_SOURCE_DIR}/openapi.yaml
                 --synthetic-map $<TARGET_FILE:openapi_synthetic_map>)
set_tests_properties(openapi_lint PROPERTIES TIMEOUT 60)
# The contract's lint by the two common OpenAPI linters, from the npm packages that
# scripts/install-dashboard.sh installs (tests/dashboard/package-lock.json): Redocly's
# recommended rules with warnings as errors (redocly.yaml) and Spectral's spectral:oas
# (.spectral.yaml), failing on warnings too. Both FAIL (never skip) without the packages. Neither
# sends telemetry or looks for updates.
set(pitwall_npm_bin ${PITWALL_SOURCE_DIR}/tests/dashboard/node_modules/.bin)
add_test(NAME openapi_redocly
         COMMAND ${pitwall_npm_bin}/redocly lint --config ${PITWALL_SOURCE_DIR}/redocly.yaml
                 ${PITWALL_SOURCE_DIR}/openapi.yaml)
add_test(NAME openapi_spectral
         COMMAND ${pitwall_npm_bin}/spectral lint --ruleset ${PITWALL_SOURCE_DIR}/.spectral.yaml
                 --fail-severity warn ${PITWALL_SOURCE_DIR}/openapi.yaml)
set_tests_properties(openapi_redocly openapi_spectral PROPERTIES TIMEOUT 60
                     ENVIRONMENT "REDOCLY_TELEMETRY=off;REDOCLY_SUPPRESS_UPDATE_NOTICE=true")
set_tests_properties(openapi_conformance PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# The Python client (clients/python) against the real binary, with Debian's pytest and pandas
# (to_dataframe() runs, never skips): a `pitwall serve` on a free loopback port with the synthetic
# maps of openapi_conformance (whose setup functions it imports), a plan compared with the CLI's
# for the same request, a small map build followed through its event stream, and a server with
# one worker and a queue of one whose 503 + Retry-After the client waits out. About 20 s.
add_test(NAME python_client
         COMMAND /usr/bin/python3 -m pytest -p no:cacheprovider -q
                 ${PITWALL_SOURCE_DIR}/clients/python/tests
                 --pitwall $<TARGET_FILE:pitwall> --synthetic-map $<TARGET_FILE:openapi_synthetic_map>)
set_tests_properties(python_client PROPERTIES TIMEOUT 180 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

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

# deploy/k8s without a cluster (docs/deploy.md): every kustomization rendered, every object
# validated against the Kubernetes schemas (kubernetes-models, installed by
# scripts/install-dashboard.sh) and against what the image and the service need, then the map
# build's Indexed Job run pod by pod on a tiny grid and its merge Job, whose map must be the
# single-process build's. Needs node; FAILS (never skips) without the packages.
add_test(NAME deploy_k8s
         COMMAND node ${PITWALL_SOURCE_DIR}/tests/deploy/k8s.mjs --pitwall $<TARGET_FILE:pitwall>)
set_tests_properties(deploy_k8s PROPERTIES TIMEOUT 120)
