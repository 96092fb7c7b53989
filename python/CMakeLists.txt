# The Python module: volrender/ (pure Python) + _volrender (C++ over vr_core), laid out as a
# package in <build>/python/volrender so PYTHONPATH=<build>/python imports the build's module.
# NO_EXTRAS: no link-time optimisation (its serial LTRANS link costs minutes on a 2-core machine).
pybind11_add_module(_volrender MODULE NO_EXTRAS module.cpp session.cpp)
target_link_libraries(_volrender PRIVATE vr_core)
target_include_directories(_volrender PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(_volrender PRIVATE -Wall -Wextra -Wshadow)
set(VR_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/volrender)
set_target_properties(_volrender PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${VR_PY_PACKAGE})
file(GLOB VR_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/volrender/*.py)
set(VR_PY_COPIES)
foreach(source ${VR_PY_SOURCES})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${VR_PY_PACKAGE}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy ${source} ${VR_PY_PACKAGE}/${name}
                     DEPENDS ${source} VERBATIM)
  list(APPEND VR_PY_COPIES ${VR_PY_PACKAGE}/${name})
endforeach()
add_custom_target(volrender_python_files ALL DEPENDS ${VR_PY_COPIES})
add_dependencies(_volrender volrender_python_files)
# pip install . (scikit-build-core): the package's .py files come from wheel.packages.
install(TARGETS _volrender LIBRARY DESTINATION volrender COMPONENT python)
