add_executable(advpr advpr_main.cpp stream_command.cpp db_command.cpp)
# opencv_videoio: `advpr stream --input VIDEO` (OpenCV VideoCapture, ffmpeg underneath).
target_link_libraries(advpr PRIVATE advpr::core opencv_videoio nlohmann_json::nlohmann_json)
# MPI is optional, like LibTorch: with Open MPI found, `mpirun -n N advpr run M`
# spreads a run's work units over the ranks (docs/distributed.md).
option(ADVPR_WITH_MPI "Build MPI support into the advpr command when MPI is found" ON)
if(ADVPR_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API from C++; not the deprecated C++ bindings
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(ADVPR_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(advpr PRIVATE MPI::MPI_CXX)
  target_compile_definitions(advpr PRIVATE ADVPR_WITH_MPI)
  message(STATUS "advpr: MPI support ON (${MPI_CXX_LIBRARIES})")
else()
  message(STATUS "advpr: MPI support OFF (install libopenmpi-dev for mpirun)")
endif()
set(ADVPR_MPI_FOUND ${MPI_CXX_FOUND} PARENT_SCOPE)
install(TARGETS advpr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
