# Warning, determinism and sanitizer flags shared by every kpmp target (through kpmp_options).
add_library(kpmp_options INTERFACE)
add_library(kpmp::options ALIAS kpmp_options)
# No fused multiply-add: the same source must give the same bits whatever the compiler fuses.
target_compile_options(kpmp_options INTERFACE -ffp-contract=off -Wall -Wextra -Wpedantic)
if(KPMP_WERROR)
  target_compile_options(kpmp_options INTERFACE -Werror)
endif()
if(KPMP_SANITIZE)
  target_compile_options(kpmp_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(kpmp_options INTERFACE -fsanitize=address,undefined)
endif()

# kpmp_add_library(name alias SOURCES ...): one layer, one namespaced target.
function(kpmp_add_library name alias)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  add_library(${alias} ALIAS ${name})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC kpmp::options ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
