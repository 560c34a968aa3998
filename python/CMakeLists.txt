# The Python package `dfcont`: the compiled module _dfcont (pybind11) and __init__.py, laid out
# in the build tree as an importable package (build/python/dfcont) and installed into the
# interpreter's site directory under the install prefix.
# NO_EXTRAS: no LTO pass (it doubles the build time for no measurable gain in a thin binding).
pybind11_add_module(dfcont_python NO_EXTRAS module.cpp)
set(dfcont_py_dir ${PROJECT_BINARY_DIR}/python/dfcont)
set_target_properties(dfcont_python PROPERTIES OUTPUT_NAME _dfcont LIBRARY_OUTPUT_DIRECTORY ${dfcont_py_dir})
target_compile_options(dfcont_python PRIVATE ${DFCONT_WARNINGS})
target_link_libraries(dfcont_python PRIVATE dfcont)
configure_file(dfcont/__init__.py ${dfcont_py_dir}/__init__.py COPYONLY)

set(DFCONT_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
  CACHE STRING "where the dfcont package goes, relative to the install prefix (Debian's site directory)")
install(TARGETS dfcont_python LIBRARY DESTINATION ${DFCONT_PYTHON_INSTALL_DIR}/dfcont)
install(FILES dfcont/__init__.py DESTINATION ${DFCONT_PYTHON_INSTALL_DIR}/dfcont)
