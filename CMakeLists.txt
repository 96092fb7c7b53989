# volrender: an OpenCL volume ray-caster checked against an independent scalar C++ reference.
cmake_minimum_required(VERSION 3.21)
project(volrender VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOLRENDER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VOLRENDER_TESTS "Build the test suite" ON)
option(VOLRENDER_FUZZ "Build libFuzzer targets (needs clang)" OFF)

# The OpenCL 1.2 API is all we use, so any conformant ICD works.
add_compile_definitions(CL_TARGET_OPENCL_VERSION=120)

find_package(OpenCL REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)  # SHA-256 of the kernel binary cache
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)  # montage's PNG reader, captions
find_package(PNG REQUIRED)          # PNG output, 8 and 16 bits (libpng-dev)
find_package(OpenEXR 3 REQUIRED)    # EXR output with depth (libopenexr-dev)
# OpenVDB and NanoVDB (Debian's libopenvdb-dev / libnanovdb-dev 10.0): .vdb/.nvdb input and .vdb
# output, all in host/volume/vdb/. Debian ships FindOpenVDB.cmake in its own folder.
list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED COMPONENTS openvdb nanovdb)

set(VR_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(VOLRENDER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Kernel sources: plain .cl/.h files embedded into the binary at build time.
file(GLOB VR_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl ${CMAKE_SOURCE_DIR}/kernels/*.h)
set(VR_EMBEDDED ${CMAKE_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${VR_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${VR_EMBEDDED} "-DINPUTS=${VR_KERNEL_FILES}"
          -P ${CMAKE_SOURCE_DIR}/scripts/embed_kernels.cmake
  DEPENDS ${VR_KERNEL_FILES} ${CMAKE_SOURCE_DIR}/scripts/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)

# The default scene (data/README.md): one frame of `volrender simulate`, embedded like the kernels.
set(VR_DEFAULT_SCENE ${CMAKE_SOURCE_DIR}/data/smoke_plume.nrrd)
set(VR_EMBEDDED_SCENE ${CMAKE_BINARY_DIR}/generated/embedded_default_scene.cpp)
add_custom_command(
  OUTPUT ${VR_EMBEDDED_SCENE}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${VR_EMBEDDED_SCENE} -DINPUT=${VR_DEFAULT_SCENE} -DSYMBOL=embedded_default_scene
          -P ${CMAKE_SOURCE_DIR}/scripts/embed_data.cmake
  DEPENDS ${VR_DEFAULT_SCENE} ${CMAKE_SOURCE_DIR}/scripts/embed_data.cmake
  COMMENT "Embedding the default scene"
  VERBATIM)

# Libraries, each depending only on those below it (docs/code-map.md):
#   vr_app (app/) -> vr_device (cl/, render/, sim/, embedded kernels), vr_reference (reference/)
#   and vr_distribute (distribute/: the k-d split of sort-last bricks, no MPI)
#   -> vr_scene (scene/) -> vr_base (volume/, image/, util/, the embedded default scene).
# vr_scene, vr_reference and vr_distribute find a poisoned CL/ folder first on their include
# path, so a stray OpenCL header there fails the build: the reference cannot share code with the
# device path through the OpenCL layer. vr_core is all of it, for the executable, the tests and the fuzzers.
function(vr_folder_sources out)
  set(files)
  foreach(folder ${ARGN})
    file(GLOB found CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/${folder}/*.cpp)
    list(APPEND files ${found})
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()
function(vr_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${VR_WARNINGS})
  target_compile_definitions(${name} PUBLIC VOLRENDER_VERSION="${PROJECT_VERSION}" GLM_FORCE_XYZW_ONLY)
  # Position-independent so the Python module (a shared object) can link the same libraries.
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
find_package(Threads REQUIRED)

vr_folder_sources(VR_BASE_SOURCES volume image util)
# OpenVDB's headers, compile definitions and include paths reach host/volume/vdb/ only (its own
# object library inside vr_base), so the rest compiles as it would without OpenVDB.
file(GLOB VR_VDB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/volume/vdb/*.cpp)
add_library(vr_vdb OBJECT ${VR_VDB_SOURCES})
# Part of vr_base, which the Python module links into a shared object: position-independent too.
set_target_properties(vr_vdb PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(vr_vdb PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR})
target_link_libraries(vr_vdb PRIVATE OpenVDB::openvdb OpenVDB::nanovdb glm::glm ZLIB::ZLIB)
target_compile_options(vr_vdb PRIVATE ${VR_WARNINGS})
# NANOVDB_USE_ZIP: zlib is linked anyway; NanoVDB's io reads zip-compressed grids then (one
# definition for every file of the folder, so they all see the same NanoVDB).
target_compile_definitions(vr_vdb PRIVATE GLM_FORCE_XYZW_ONLY NANOVDB_USE_ZIP=1)
vr_library(vr_base ${VR_BASE_SOURCES} ${VR_EMBEDDED_SCENE} $<TARGET_OBJECTS:vr_vdb>)
target_include_directories(vr_base SYSTEM PUBLIC ${STB_INCLUDE_DIR})
target_link_libraries(vr_base PUBLIC glm::glm nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads PNG::PNG OpenEXR::OpenEXR)
target_link_libraries(vr_base INTERFACE $<LINK_ONLY:OpenVDB::openvdb>)

set(VR_NO_OPENCL_INCLUDE ${CMAKE_SOURCE_DIR}/host/build_checks/no_opencl)
vr_folder_sources(VR_SCENE_SOURCES scene)
vr_library(vr_scene ${VR_SCENE_SOURCES})
target_include_directories(vr_scene BEFORE PRIVATE ${VR_NO_OPENCL_INCLUDE})
target_link_libraries(vr_scene PUBLIC vr_base)

vr_folder_sources(VR_REFERENCE_SOURCES reference)
vr_library(vr_reference ${VR_REFERENCE_SOURCES})
target_include_directories(vr_reference BEFORE PRIVATE ${VR_NO_OPENCL_INCLUDE})
target_link_libraries(vr_reference PUBLIC vr_scene)

vr_folder_sources(VR_DISTRIBUTE_SOURCES distribute)
vr_library(vr_distribute ${VR_DISTRIBUTE_SOURCES})
target_include_directories(vr_distribute BEFORE PRIVATE ${VR_NO_OPENCL_INCLUDE})
target_link_libraries(vr_distribute PUBLIC vr_scene)

vr_folder_sources(VR_DEVICE_SOURCES cl render sim)
vr_library(vr_device ${VR_DEVICE_SOURCES} ${VR_EMBEDDED})
target_link_libraries(vr_device PUBLIC vr_scene OpenCL::OpenCL PkgConfig::NETTLE)

vr_folder_sources(VR_APP_SOURCES app)
vr_library(vr_app ${VR_APP_SOURCES})
target_link_libraries(vr_app PUBLIC vr_device vr_reference vr_distribute CLI11::CLI11)

add_library(vr_core INTERFACE)
target_link_libraries(vr_core INTERFACE vr_app)

add_executable(volrender host/main.cpp)
target_link_libraries(volrender PRIVATE vr_core)
target_compile_options(volrender PRIVATE ${VR_WARNINGS})

# volrender-mpi (docs/mpi.md): built where MPI is found; a build without MPI has the rest.
# host/mpi/ is the only code that includes mpi.h.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  vr_library(vr_mpi host/mpi/compositor.cpp host/mpi/agree.cpp host/mpi/bench.cpp)
  target_link_libraries(vr_mpi PUBLIC vr_app MPI::MPI_CXX)
  add_executable(volrender-mpi host/mpi/main.cpp)
  target_link_libraries(volrender-mpi PRIVATE vr_mpi)
  target_compile_options(volrender-mpi PRIVATE ${VR_WARNINGS})
else()
  message(STATUS "MPI not found: volrender-mpi is not built (scripts/setup.sh installs OpenMPI)")
endif()

if(VOLRENDER_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  file(GLOB VR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  # The VDB and channel tests write their files with OpenVDB: only they see its headers (as
  # vr_vdb above).
  list(FILTER VR_TEST_SOURCES EXCLUDE REGEX "/tests/test_(vdb|channels)\\.cpp$")
  add_library(vr_test_vdb OBJECT tests/test_vdb.cpp tests/test_channels.cpp)
  target_link_libraries(vr_test_vdb PRIVATE vr_core Catch2::Catch2 OpenVDB::openvdb OpenVDB::nanovdb)
  target_compile_definitions(vr_test_vdb PRIVATE VOLRENDER_EXE="$<TARGET_FILE:volrender>" VOLRENDER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_executable(vr_tests ${VR_TEST_SOURCES} $<TARGET_OBJECTS:vr_test_vdb>)
  target_link_libraries(vr_tests PRIVATE vr_core Catch2::Catch2)
  target_compile_options(vr_tests PRIVATE ${VR_WARNINGS})
  target_compile_definitions(vr_tests PRIVATE
    VOLRENDER_EXE="$<TARGET_FILE:volrender>"
    VOLRENDER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(vr_tests volrender)
  # Device tests carry the ctest label "device"; a user with no OpenCL device opts out with
  # `ctest -LE device`. They are never skipped silently: without a device they fail.
  # The kernel binary cache of the tests (and of the volrender runs they start) stays in the
  # build tree, as the scripts keep POCL_CACHE_DIR there, never in the user's ~/.cache.
  set(VR_TEST_ENVIRONMENT "VOLRENDER_CACHE_DIR=${CMAKE_BINARY_DIR}/volrender-cache")
  catch_discover_tests(vr_tests TEST_SPEC "[device]" TEST_PREFIX "device: "
                       PROPERTIES LABELS device ENVIRONMENT "${VR_TEST_ENVIRONMENT}")
  catch_discover_tests(vr_tests TEST_SPEC "~[device]" TEST_PREFIX "host: "
                       PROPERTIES LABELS host ENVIRONMENT "${VR_TEST_ENVIRONMENT}")
endif()

# MPI tests (ctest label "mpi"): Release only (mpirun under the sanitizers reports OpenMPI's own
# leaks), one MPI job at a time, oversubscribed 2-core CI, one PoCL thread per rank. Running as
# root (CI containers) needs OpenMPI's two opt-ins; vader's single-copy mechanism (CMA) is
# refused inside containers, hence "none".
if(VOLRENDER_TESTS AND MPI_CXX_FOUND AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT VOLRENDER_SANITIZE)
  add_executable(vr_mpi_tests tests/mpi/test_compositor.cpp)
  target_link_libraries(vr_mpi_tests PRIVATE vr_mpi)
  target_compile_options(vr_mpi_tests PRIVATE ${VR_WARNINGS})
  set(VR_MPI_ENVIRONMENT OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
      OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_rmaps_base_oversubscribe=1
      POCL_MAX_PTHREAD_COUNT=1 ${VR_TEST_ENVIRONMENT})
  foreach(P 1 2 3 4 5)
    add_test(NAME "mpi: compositor P=${P}"
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${P} --oversubscribe $<TARGET_FILE:vr_mpi_tests>)
  endforeach()
  add_test(NAME "mpi: render --distribute"
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/mpi/test_render.sh ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:volrender-mpi> $<TARGET_FILE:volrender> ${CMAKE_BINARY_DIR}/mpi-test)
  set(VR_MPI_TESTS "mpi: render --distribute")
  foreach(P 1 2 3 4 5)
    list(APPEND VR_MPI_TESTS "mpi: compositor P=${P}")
  endforeach()
  set_tests_properties(${VR_MPI_TESTS}
                       PROPERTIES LABELS mpi RESOURCE_LOCK mpi TIMEOUT 120 ENVIRONMENT "${VR_MPI_ENVIRONMENT}")
  # test_bricks.sh in groups (GROUP:TIMEOUT in seconds), each a ctest with its own folder, so
  # that each stays well inside its timeout on a busy machine: the timeouts are at least 4x each
  # group's time measured on a loaded machine with empty kernel caches (docs/tests.md).
  foreach(GROUP_TIMEOUT composite:120 compositing:120 mip-minip:240 average-isosurface:240 files:120
                        planes:240 bench:120 failures:120 late-failures:120)
    string(REPLACE ":" ";" GROUP_TIMEOUT "${GROUP_TIMEOUT}")
    list(GET GROUP_TIMEOUT 0 GROUP)
    list(GET GROUP_TIMEOUT 1 TIMEOUT)
    add_test(NAME "mpi: render --distribute bricks: ${GROUP}"
             COMMAND bash ${CMAKE_SOURCE_DIR}/tests/mpi/test_bricks.sh ${MPIEXEC_EXECUTABLE}
                     $<TARGET_FILE:volrender-mpi> $<TARGET_FILE:volrender>
                     ${CMAKE_BINARY_DIR}/mpi-bricks-test-${GROUP} ${GROUP})
    set_tests_properties("mpi: render --distribute bricks: ${GROUP}"
                         PROPERTIES LABELS mpi RESOURCE_LOCK mpi TIMEOUT ${TIMEOUT}
                                    ENVIRONMENT "${VR_MPI_ENVIRONMENT}")
  endforeach()
endif()

if(VOLRENDER_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The Python module (python/, `import volrender`), built by default when a Python with its headers
# and pybind11 are found. scripts/build.sh passes Python3_EXECUTABLE=/usr/bin/python3 where it
# exists (Debian's interpreter, whose python3-numpy the tests use); `pip install .` passes its own.
# NumPy is needed at run time only: pybind11's numpy.h loads its C API when the module imports.
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(VR_PYTHON_DEFAULT ON)
else()
  set(VR_PYTHON_DEFAULT OFF)
endif()
option(VOLRENDER_PYTHON "Build the Python module (needs pybind11 and the Python headers)" ${VR_PYTHON_DEFAULT})
if(VOLRENDER_PYTHON)
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(FATAL_ERROR "VOLRENDER_PYTHON needs Python 3 with its headers (python3-dev) and pybind11 (pybind11-dev)")
  endif()
  message(STATUS "Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
  add_subdirectory(python)
endif()
