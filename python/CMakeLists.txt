# The Python module `opspace` (pybind11 over the public C++ API; docs/python.md).
#
# Built into ${CMAKE_BINARY_DIR}/python/opspace (importable with PYTHONPATH=build/python) and
# installed by `cmake --install` into the prefix's Python site folder (OPSPACE_PYTHON_INSTALL_DIR,
# relative to the prefix). The interpreter is Debian's /usr/bin/python3 unless Python_EXECUTABLE
# says otherwise: numpy, pandas and pytest come from Debian's python3-* packages, which only
# that interpreter sees.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "opspace: the Python module is not built (needs python3-dev and pybind11-dev; .ci/install-deps installs them)")
  set(OPSPACE_PYTHON_BUILT OFF PARENT_SCOPE)
  return()
endif()
set(OPSPACE_PYTHON_BUILT ON PARENT_SCOPE)
set(OPSPACE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

pybind11_add_module(opspace_python MODULE
  src/module.cpp src/convert.cpp src/bind_errors.cpp src/bind_model.cpp src/bind_batch.cpp
  src/bind_orientation.cpp src/bind_systems.cpp src/bind_simulation.cpp src/bind_studies.cpp
  src/bind_benchmark.cpp src/bind_view.cpp)
target_link_libraries(opspace_python PRIVATE opspace::opspace opspace_compile_options)
set(py_build_dir ${CMAKE_BINARY_DIR}/python/opspace)
set_target_properties(opspace_python PROPERTIES OUTPUT_NAME _opspace
  LIBRARY_OUTPUT_DIRECTORY ${py_build_dir})

# The pure-Python part and the type stubs: links in the build tree (an edit is seen at once).
file(MAKE_DIRECTORY ${py_build_dir})
set(OPSPACE_PYTHON_FILES __init__.py _runs.py _toml.py _view.py _opspace.pyi py.typed)
foreach(f ${OPSPACE_PYTHON_FILES})
  if(NOT EXISTS ${py_build_dir}/${f})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/opspace/${f} ${py_build_dir}/${f} SYMBOLIC)
  endif()
endforeach()

# Where `cmake --install` puts the package, relative to the prefix: the interpreter's own
# scheme for a prefix. Debian's interpreter reads lib/python3.X/dist-packages under /usr and
# /usr/local; under another prefix P, point PYTHONPATH at P/<this>.
if(NOT DEFINED OPSPACE_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
    "import sys, sysconfig; v = '%d.%d' % sys.version_info[:2]; debian = 'posix_local' in sysconfig.get_scheme_names(); print('lib/python' + v + '/dist-packages' if debian else sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '', 'base': ''}).lstrip('/'))"
    OUTPUT_VARIABLE py_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(OPSPACE_PYTHON_INSTALL_DIR ${py_site} CACHE STRING "Install folder of the Python package, relative to the prefix")
endif()
set(OPSPACE_PYTHON_INSTALL_DIR ${OPSPACE_PYTHON_INSTALL_DIR} PARENT_SCOPE)
# The installed module finds libopspace_integrators beside the other libraries.
file(RELATIVE_PATH py_to_lib /opspace_prefix/${OPSPACE_PYTHON_INSTALL_DIR}/opspace /opspace_prefix/${CMAKE_INSTALL_LIBDIR})
# Two layouts, one binary: under a prefix the module finds libopspace_integrators in the prefix's
# library folder; in the self-contained package `pip install .` makes, in opspace/lib beside it.
set_target_properties(opspace_python PROPERTIES INSTALL_RPATH "$ORIGIN/${py_to_lib};$ORIGIN/lib")
install(TARGETS opspace_python LIBRARY DESTINATION ${OPSPACE_PYTHON_INSTALL_DIR}/opspace COMPONENT python)
list(TRANSFORM OPSPACE_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/opspace/)
install(FILES ${OPSPACE_PYTHON_FILES} DESTINATION ${OPSPACE_PYTHON_INSTALL_DIR}/opspace COMPONENT python)

# The self-contained package (setup.py: cmake --install --component python_wheel): the module,
# libopspace_integrators in opspace/lib and the data folder in opspace/share/opspace (found
# beside the library, as under a prefix). Not part of a plain `cmake --install`.
install(TARGETS opspace_python LIBRARY DESTINATION opspace COMPONENT python_wheel EXCLUDE_FROM_ALL)
install(FILES ${OPSPACE_PYTHON_FILES} DESTINATION opspace COMPONENT python_wheel EXCLUDE_FROM_ALL)
install(TARGETS opspace_integrators LIBRARY DESTINATION opspace/lib NAMELINK_SKIP COMPONENT python_wheel EXCLUDE_FROM_ALL)
install(FILES ${PROJECT_SOURCE_DIR}/systems/robots.toml ${PROJECT_SOURCE_DIR}/systems/macro_mini.toml
  ${PROJECT_SOURCE_DIR}/systems/multi_arm.toml ${PROJECT_SOURCE_DIR}/systems/README.md
  DESTINATION opspace/share/opspace/systems COMPONENT python_wheel EXCLUDE_FROM_ALL)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/systems/models DESTINATION opspace/share/opspace/systems
  COMPONENT python_wheel EXCLUDE_FROM_ALL)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/studies/specs ${PROJECT_SOURCE_DIR}/studies/scenarios ${PROJECT_SOURCE_DIR}/studies/plots
  DESTINATION opspace/share/opspace/studies COMPONENT python_wheel EXCLUDE_FROM_ALL PATTERN "__pycache__" EXCLUDE)
if(OPSPACE_HAVE_VIEWER)  # the 3-D viewer's bundle (studies/CMakeLists.txt), for opspace.view
  install(FILES ${OPSPACE_VIEWER_BUNDLE} DESTINATION opspace/share/opspace/viewer COMPONENT python_wheel EXCLUDE_FROM_ALL)
endif()
