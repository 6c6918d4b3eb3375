# engine/: pure computation. No HTTP, JSON or SQL here; each area is its own library.
add_library(pitwall_model INTERFACE)
target_include_directories(pitwall_model INTERFACE ${PITWALL_SOURCE_DIR})
# Number formatting in messages and reports, everywhere (libfmt: GCC 12's libstdc++ has no
# <format>).
target_link_libraries(pitwall_model INTERFACE fmt::fmt)

# pitwall_engine_library(NAME [DEPENDENCY ...]): a static library from the area's *.cpp files
# (header-only while an area has none), linked publicly to its dependencies.
function(pitwall_engine_library name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT sources)
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE pitwall_model ${ARGN})
    return()
  endif()
  add_library(${name} STATIC ${sources})
  target_link_libraries(${name} PUBLIC pitwall_model ${ARGN} PRIVATE pitwall_warnings)
endfunction()

# The one Ipopt adapter for every SmoothNlp (engine/model/smooth_nlp.hpp): the rest of
# engine/model stays header-only and Ipopt-free; the lap and race libraries link this.
# cached_mumps.cpp is MUMPS behind Ipopt's MA27 hook, its analysis kept across Ipopt runs;
# Debian's sequential MUMPS (the one Debian's Ipopt links) has no pkg-config file.
find_library(PITWALL_DMUMPS_SEQ dmumps_seq REQUIRED)
# LAPACK's Bunch-Kaufman (dsytrf) for the last dense block of frontal_ldlt.cpp.
find_library(PITWALL_LAPACK lapack REQUIRED)
add_library(pitwall_ipopt_adapter STATIC ${CMAKE_CURRENT_SOURCE_DIR}/model/ipopt_adapter.cpp
                                         ${CMAKE_CURRENT_SOURCE_DIR}/model/cached_mumps.cpp
                                         ${CMAKE_CURRENT_SOURCE_DIR}/model/slack_elimination.cpp
                                         ${CMAKE_CURRENT_SOURCE_DIR}/model/frontal_ldlt.cpp)
target_link_libraries(pitwall_ipopt_adapter PUBLIC pitwall_model PkgConfig::IPOPT
                      PRIVATE pitwall_warnings ${PITWALL_DMUMPS_SEQ} ${PITWALL_LAPACK})

add_subdirectory(track)
add_subdirectory(qss)
add_subdirectory(lap)
add_subdirectory(map)
add_subdirectory(race)
add_subdirectory(ident)
add_subdirectory(revision)
add_subdirectory(analysis)
add_subdirectory(race_direct)

add_library(pitwall_engine INTERFACE)
target_link_libraries(pitwall_engine INTERFACE pitwall_track pitwall_qss pitwall_lap pitwall_map pitwall_race pitwall_ident
                      pitwall_analysis pitwall_lap_revision pitwall_race_direct)
