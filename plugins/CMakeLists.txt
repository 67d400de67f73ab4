add_subdirectory(attacks)
add_subdirectory(descriptors)
add_subdirectory(detectors)
add_subdirectory(navigators)
