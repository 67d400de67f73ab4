# The advpr Python package: python/advpr (pure Python: plugin decorators,
# results as DataFrames, the run/validate door) and its compiled part
# advpr._advpr (the kernel). It lies in <prefix>/lib/advpr/python, in the
# build tree and once installed: PYTHONPATH=<prefix>/lib/advpr/python.
set(ADVPR_PYTHON_DIR ${PROJECT_BINARY_DIR}/lib/advpr/python/advpr)
# The sources, the compiled module's type stub and the PEP 561 marker (py.typed).
file(GLOB advpr_python_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/advpr CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/advpr/*.py ${CMAKE_CURRENT_SOURCE_DIR}/advpr/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/advpr/py.typed)
foreach(source ${advpr_python_sources})
  configure_file(advpr/${source} ${ADVPR_PYTHON_DIR}/${source} COPYONLY)
endforeach()
# The package's version, stamped from the project's (advpr.__version__).
file(WRITE ${PROJECT_BINARY_DIR}/python_version.py.in "__version__ = \"@PROJECT_VERSION@\"\n")
configure_file(${PROJECT_BINARY_DIR}/python_version.py.in ${ADVPR_PYTHON_DIR}/_version.py @ONLY)

pybind11_add_module(advpr_python_module MODULE door.cpp)
# Installed: the kernel three folders up, or at the prefix's lib/ when pip has copied the module elsewhere.
set_target_properties(advpr_python_module PROPERTIES OUTPUT_NAME _advpr LIBRARY_OUTPUT_DIRECTORY ${ADVPR_PYTHON_DIR}
  INSTALL_RPATH "$ORIGIN/../../..;${CMAKE_INSTALL_PREFIX}/lib")
target_link_libraries(advpr_python_module PRIVATE advpr_core)

install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/advpr DESTINATION lib/advpr/python FILES_MATCHING PATTERN "*.py"
  PATTERN "*.pyi" PATTERN "py.typed")
install(TARGETS advpr_python_module LIBRARY DESTINATION lib/advpr/python/advpr)
install(FILES ${ADVPR_PYTHON_DIR}/_version.py DESTINATION lib/advpr/python/advpr)
