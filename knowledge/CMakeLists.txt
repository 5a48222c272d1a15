# kpmp::knowledge: K_s (OWL ontology + individuals) and the reasoning process (Alg. 1) run as
# Prolog rules in an embedded SWI-Prolog 9. Nothing of Prolog appears in its public headers.
pkg_check_modules(SWIPL REQUIRED IMPORTED_TARGET swipl)
# The Prolog home (boot files, library): where libswipl looks for its resources at
# PL_initialise. pkg-config gives only include/lib dirs; the home is the include dir's parent
# on every layout SWI-Prolog installs (Debian: /usr/lib/swi-prolog). SWI_HOME_DIR overrides it
# at run time.
pkg_get_variable(SWIPL_INCLUDEDIR swipl includedir)
get_filename_component(KPMP_SWIPL_HOME "${SWIPL_INCLUDEDIR}" DIRECTORY)

# The bridge's Prolog side (bridge.pl) is compiled into the library as a string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/bridge.pl KPMP_BRIDGE_PL)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bridge.pl)
configure_file(bridge_pl.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/knowledge/bridge_pl.h @ONLY)

kpmp_add_library(kpmp_knowledge kpmp::knowledge
  SOURCES
    reasoner.cpp
    xml_prescan.cpp
  PUBLIC_LIBS
    kpmp::core
  PRIVATE_LIBS
    PkgConfig::SWIPL
)
target_include_directories(kpmp_knowledge PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(kpmp_knowledge PRIVATE KPMP_SWIPL_HOME="${KPMP_SWIPL_HOME}")
