# api/: JSON <-> engine types, validation, named errors, and the use-case functions that the
# CLI and the server both call.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(pitwall_api STATIC ${sources})
# The version header (api/version.hpp), generated from the project's version.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/api/version.hpp @ONLY)
target_include_directories(pitwall_api PUBLIC ${PITWALL_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(pitwall_api PUBLIC pitwall_engine pitwall_storage nlohmann_json::nlohmann_json
                      PRIVATE OpenSSL::Crypto pitwall_warnings)
# Built-in data is found at run time (api/data_dir.hpp): no path is compiled in.
