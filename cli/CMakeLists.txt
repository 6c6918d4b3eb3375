file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(pitwall_cli STATIC ${sources})
target_include_directories(pitwall_cli PUBLIC ${PITWALL_SOURCE_DIR})
target_link_libraries(pitwall_cli PUBLIC pitwall_api pitwall_server PRIVATE pitwall_warnings)

add_executable(pitwall main.cpp)
target_link_libraries(pitwall PRIVATE pitwall_cli pitwall_warnings)
