advpr_add_plugin(detector_simulated_aad simulated_aad.cpp)
advpr_add_plugin(detector_match_ratio match_ratio.cpp)
advpr_add_plugin(detector_temporal_consistency temporal_consistency.cpp)
advpr_add_plugin(detector_feature_statistics feature_statistics.cpp)
advpr_add_plugin(detector_integrity_monitor integrity_monitor.cpp)
advpr_add_plugin(detector_image_statistics image_statistics.cpp)
advpr_add_plugin(detector_carson_integrity carson_integrity.cpp)

# Claxton et al.'s MLP trains with LibTorch (found in plugins/CMakeLists.txt);
# without it this one detector is not built.
if(ADVPR_HAVE_TORCH)
  advpr_add_plugin(detector_claxton_integrity claxton_integrity.cpp integrity_mlp.cpp statistical_features.cpp)
  target_link_libraries(advpr_detector_claxton_integrity PRIVATE ${TORCH_LIBRARIES})
endif()
