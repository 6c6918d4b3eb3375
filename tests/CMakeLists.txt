include(GoogleTest)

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
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(dir model track qss lap api storage cli map race mapbuild lap_cli race_api)
  pitwall_test_dir(${dir})
endforeach()

# Formatting is part of the quality bar: every C++ file must match .clang-format.
add_test(NAME clang_format COMMAND ${PITWALL_SOURCE_DIR}/scripts/check-format.sh)
