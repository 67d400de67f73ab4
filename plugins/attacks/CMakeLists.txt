# One shared library per attack, as the paper's four attack sources.
advpr_add_plugin(attack_flat flat.cpp)
advpr_add_plugin(attack_random random.cpp)
advpr_add_plugin(attack_query query.cpp)
advpr_add_plugin(attack_reference reference.cpp)
advpr_add_plugin(attack_square square.cpp)
advpr_add_plugin(attack_odometry_drift odometry_drift.cpp)
advpr_add_plugin(attack_score_search score_search.cpp)
advpr_add_plugin(attack_score_descent score_descent.cpp)

# FGSM/PGD, the image-space drift and the detector-in-the-loss PGD need LibTorch (found in plugins/CMakeLists.txt); without it the
# plugin is not built and everything else builds and tests as before.
if(ADVPR_HAVE_TORCH)
  advpr_add_plugin(attack_fgsm fgsm.cpp)
  target_link_libraries(advpr_attack_fgsm PRIVATE ${TORCH_LIBRARIES})
  target_include_directories(advpr_attack_fgsm PRIVATE ${PROJECT_SOURCE_DIR}/plugins)
  advpr_add_plugin(attack_image_drift image_drift.cpp)
  target_link_libraries(advpr_attack_image_drift PRIVATE ${TORCH_LIBRARIES})
  target_include_directories(advpr_attack_image_drift PRIVATE ${PROJECT_SOURCE_DIR}/plugins)
  advpr_add_plugin(attack_detector_pgd detector_pgd.cpp)
  target_link_libraries(advpr_attack_detector_pgd PRIVATE ${TORCH_LIBRARIES})
  target_include_directories(advpr_attack_detector_pgd PRIVATE ${PROJECT_SOURCE_DIR}/plugins)
endif()
