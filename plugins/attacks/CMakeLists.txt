# One shared library per attack, as the paper's four attack sources.
advpr_add_plugin(attack_flat flat.cpp)
advpr_add_plugin(attack_random random.cpp)
advpr_add_plugin(attack_query query.cpp)
advpr_add_plugin(attack_reference reference.cpp)

# FGSM/PGD needs LibTorch (Debian: libtorch-dev). Without it the plugin is not
# built and everything else builds and tests as before.
option(ADVPR_WITH_TORCH "Build the LibTorch-based fgsm attack when LibTorch is found" ON)
if(ADVPR_WITH_TORCH)
  find_package(Torch QUIET)
endif()
if(ADVPR_WITH_TORCH AND Torch_FOUND)
  advpr_add_plugin(attack_fgsm fgsm.cpp)
  target_link_libraries(advpr_attack_fgsm PRIVATE ${TORCH_LIBRARIES})
  set(ADVPR_HAVE_TORCH ON CACHE INTERNAL "")
else()
  message(STATUS "LibTorch not found: the fgsm attack is not built (apt-get install libtorch-dev)")
  set(ADVPR_HAVE_TORCH OFF CACHE INTERNAL "")
endif()
