# advpr_add_plugin(NAME SOURCES...)
# Builds one advpr plugin as a MODULE library named advpr_<NAME>.so.
# Used in-tree and, through the installed CMake package, by third parties.
function(advpr_add_plugin name)
  add_library(advpr_${name} MODULE ${ARGN})
  # Plugins see the plugin API only (advpr::api), never the kernel: an
  # undefined symbol -- a call into the kernel -- fails the link, not a run.
  target_link_libraries(advpr_${name} PRIVATE advpr::api)
  if(NOT ADVPR_SANITIZE AND NOT ADVPR_FUZZ)  # sanitizer runtimes resolve at load time
    target_link_options(advpr_${name} PRIVATE -Wl,--no-undefined)
  endif()
  set_target_properties(advpr_${name} PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
  # The conformance suite lists the plugins on disk when its tests are
  # discovered; in-tree, it depends on every plugin target recorded here.
  set_property(GLOBAL APPEND PROPERTY ADVPR_PLUGIN_TARGETS advpr_${name})
  if(DEFINED ADVPR_PLUGIN_OUTPUT_DIR)
    set_target_properties(advpr_${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ADVPR_PLUGIN_OUTPUT_DIR})
  endif()
  if(DEFINED ADVPR_PLUGIN_SUBDIR)
    install(TARGETS advpr_${name} LIBRARY DESTINATION ${ADVPR_PLUGIN_SUBDIR})
  endif()
endfunction()
