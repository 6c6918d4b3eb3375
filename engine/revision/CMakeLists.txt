# engine::lap_solver_revision() (lap_solver_revision.hpp): a hash of what defines a lap solve's
# answer, computed at build time. The list of files is globbed again when files are added or
# removed (CONFIGURE_DEPENDS), and the hash is computed again when any of them changes (the
# custom command depends on them all).
set(pitwall_revision_dirs engine/model engine/track engine/qss engine/lap)
set(pitwall_revision_files "")
set(pitwall_revision_paths "")
foreach(dir IN LISTS pitwall_revision_dirs)
  file(GLOB found CONFIGURE_DEPENDS RELATIVE ${PITWALL_SOURCE_DIR} ${PITWALL_SOURCE_DIR}/${dir}/*.hpp
       ${PITWALL_SOURCE_DIR}/${dir}/*.cpp)
  list(APPEND pitwall_revision_files ${found})
endforeach()
foreach(file IN LISTS pitwall_revision_files)
  list(APPEND pitwall_revision_paths ${PITWALL_SOURCE_DIR}/${file})
endforeach()

set(generated ${CMAKE_CURRENT_BINARY_DIR}/lap_solver_revision.cpp)
# The ;-list goes to the script as one argument with | separators (a ; would split it).
string(REPLACE ";" "|" files_arg "${pitwall_revision_files}")
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -DROOT=${PITWALL_SOURCE_DIR} "-DFILES_BARS=${files_arg}"
          "-DEXTRA=ipopt ${IPOPT_VERSION}" -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/lap_solver_revision.cpp.in
          -DOUTPUT=${generated} -P ${CMAKE_CURRENT_SOURCE_DIR}/hash_sources.cmake
  DEPENDS ${pitwall_revision_paths} ${CMAKE_CURRENT_SOURCE_DIR}/lap_solver_revision.cpp.in
          ${CMAKE_CURRENT_SOURCE_DIR}/hash_sources.cmake
  COMMENT "Hashing the lap solver's sources"
  VERBATIM)

add_library(pitwall_lap_revision STATIC ${generated})
target_link_libraries(pitwall_lap_revision PUBLIC pitwall_model PRIVATE pitwall_warnings)
