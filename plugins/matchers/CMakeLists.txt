advpr_add_plugin(matcher_nearest nearest.cpp)
advpr_add_plugin(matcher_seqslam seqslam.cpp)
advpr_add_plugin(matcher_route_filter route_filter.cpp)
