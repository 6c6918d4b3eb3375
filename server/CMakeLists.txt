# server/: the HTTP service over Debian's cpp-httplib 0.11.4 (a compiled library:
# its pkg-config flags must match how it was built). No solver runs in this library's threads:
# every use case goes to `pitwall worker` processes through the compute queue.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(pitwall_server STATIC ${sources})
target_include_directories(pitwall_server PUBLIC ${PITWALL_SOURCE_DIR})
target_link_libraries(pitwall_server PUBLIC pitwall_api pitwall_storage PkgConfig::HTTPLIB
                      Threads::Threads PRIVATE pitwall_warnings)
