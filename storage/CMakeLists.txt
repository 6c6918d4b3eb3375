# storage/: every SQL statement of Pitwall, over SQLite. Depends on nothing but SQLite and the
# standard library; api/ converts between its records and engine types.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(pitwall_storage STATIC ${sources})
target_include_directories(pitwall_storage PUBLIC ${PITWALL_SOURCE_DIR})
target_link_libraries(pitwall_storage PUBLIC SQLite::SQLite3 PRIVATE pitwall_warnings)
