# advpr_add_plugin(NAME SOURCES...)
# Builds one advpr plugin as a MODULE library named advpr_<NAME>.so.
# Used in-tree and, through the installed CMake package, by third parties.
function(advpr_add_plugin name)
  add_library(advpr_${name} MODULE ${ARGN})
  target_link_libraries(advpr_${name} PRIVATE advpr::core)
  set_target_properties(advpr_${name} PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
  if(DEFINED ADVPR_PLUGIN_OUTPUT_DIR)
    set_target_properties(advpr_${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ADVPR_PLUGIN_OUTPUT_DIR})
  endif()
  if(DEFINED ADVPR_PLUGIN_SUBDIR)
    install(TARGETS advpr_${name} LIBRARY DESTINATION ${ADVPR_PLUGIN_SUBDIR})
  endif()
endfunction()
