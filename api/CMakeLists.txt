# api/: JSON <-> engine types, validation, named errors, and the use-case functions that the
# CLI and the server both call.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(pitwall_api STATIC ${sources})
target_include_directories(pitwall_api PUBLIC ${PITWALL_SOURCE_DIR})
target_link_libraries(pitwall_api PUBLIC pitwall_engine pitwall_storage nlohmann_json::nlohmann_json
                      PRIVATE OpenSSL::Crypto pitwall_warnings)
# Where built-in data (cars, regulations, tracks, maps) is found unless PITWALL_DATA_DIR is set,
# and the shared public data (racing lines) beside the checkout.
target_compile_definitions(pitwall_api PRIVATE PITWALL_DEFAULT_DATA_DIR="${PITWALL_SOURCE_DIR}/data"
                           PITWALL_DEFAULT_SHARED_DIR="${PITWALL_SHARED_DIR}"
                           PITWALL_VERSION="${PROJECT_VERSION}")
