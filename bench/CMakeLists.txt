# Benchmarks: timings live here, never in pass/fail tests. See docs/benchmarks.md.
find_package(benchmark REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # The shared data is found at run time (api::shared_dir()), as by the pitwall binary.
  target_link_libraries(${name} PRIVATE pitwall_api pitwall_engine benchmark::benchmark
                        pitwall_warnings)
endforeach()
