advpr_add_plugin(defence_jpeg jpeg.cpp)
target_link_libraries(advpr_defence_jpeg PRIVATE opencv_imgcodecs)  # the kernel does not link the codecs
advpr_add_plugin(defence_filter filter.cpp)
advpr_add_plugin(defence_bit_depth bit_depth.cpp)
advpr_add_plugin(defence_randomised randomised.cpp)
advpr_add_plugin(defence_clip clip.cpp)
advpr_add_plugin(defence_pca pca.cpp)
