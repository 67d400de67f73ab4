add_executable(advpr advpr_main.cpp)
target_link_libraries(advpr PRIVATE advpr::core yaml-cpp)
install(TARGETS advpr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
