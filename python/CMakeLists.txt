# The Python module: package nlocsm = __init__.py + the extension nlocsm._nlocsm (pybind11) +
# type stubs. The bindings live here, outside the I/O-free core, and link nlocsm_core and
# nlocsm_io (maps) like any other user of the library.

set(NLOCSM_PYTHON_INSTALL_DIR "lib/python3/dist-packages/nlocsm" CACHE STRING
    "Folder of the nlocsm Python package under the install prefix")

# Prefer an interpreter that can import numpy: a python3 found first on PATH (a pyenv shim, a
# bare virtualenv) would otherwise build a module its tests cannot run. -DPython3_EXECUTABLE=...
# overrides the probe.
if(NOT Python3_EXECUTABLE)
  string(REPLACE ":" ";" nlocsm_path_dirs "$ENV{PATH}")
  foreach(dir IN LISTS nlocsm_path_dirs ITEMS /usr/bin)
    if(dir AND EXISTS "${dir}/python3")
      execute_process(COMMAND "${dir}/python3" -c "import numpy"
                      RESULT_VARIABLE nlocsm_numpy_rc OUTPUT_QUIET ERROR_QUIET)
      if(nlocsm_numpy_rc EQUAL 0)
        set(Python3_EXECUTABLE "${dir}/python3" CACHE FILEPATH
            "Python interpreter the nlocsm module is built for (must import numpy)")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
message(STATUS "nlocsm: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(nlocsm_py_package_dir "${CMAKE_CURRENT_BINARY_DIR}/nlocsm")
# NO_EXTRAS: no link-time optimisation of the thin glue (the matching code is in the static
# libraries, built without it) and no stripping.
pybind11_add_module(_nlocsm MODULE NO_EXTRAS
  src/module.cpp
  src/pose_bindings.cpp
  src/grid_bindings.cpp
  src/config_bindings.cpp
  src/matcher_bindings.cpp
  src/slam_bindings.cpp
  src/localizer_bindings.cpp
  src/binding_helpers.cpp)
# pybind11 and Python come in through imported targets, so their headers are SYSTEM includes
# and the project's warnings apply to the binding code only.
target_link_libraries(_nlocsm PRIVATE nlocsm_core nlocsm_io nlocsm_localization nlocsm_warnings)
target_compile_definitions(_nlocsm PRIVATE NLOCSM_VERSION="${PROJECT_VERSION}")
# nlocsm_io drags in the SLAM library's shared dependencies (Ceres, ...), which the module never
# calls: keep them out of its load list.
target_link_options(_nlocsm PRIVATE LINKER:--as-needed)
# The build tree holds a usable package (the $<0:> keeps multi-config generators from adding a
# per-configuration subfolder).
set_target_properties(_nlocsm PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${nlocsm_py_package_dir}$<0:>")

set(nlocsm_py_files __init__.py _nlocsm.pyi py.typed)
foreach(f IN LISTS nlocsm_py_files)
  configure_file(nlocsm/${f} "${nlocsm_py_package_dir}/${f}" COPYONLY)
endforeach()
list(TRANSFORM nlocsm_py_files PREPEND nlocsm/)

install(TARGETS _nlocsm LIBRARY DESTINATION "${NLOCSM_PYTHON_INSTALL_DIR}" COMPONENT python)
install(FILES ${nlocsm_py_files} DESTINATION "${NLOCSM_PYTHON_INSTALL_DIR}" COMPONENT python)

if(NLOCSM_BUILD_TESTS)
  set(nlocsm_py_test_env
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "NLOCSM_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "NLOCSM_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "NLOCSM_SHARED_DIR=${NLOCSM_SHARED_DIR}"
    "NLOCSM_CMAKE=${CMAKE_COMMAND}"
    "NLOCSM_CLI=$<TARGET_FILE:nlocsm>")
  # A sanitised module loads into an uninstrumented interpreter only with the ASan runtime
  # first, and libstdc++ before it initialises (else it cannot intercept C++ throws). CPython's
  # own allocations at exit are not leaks worth reporting.
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE nlocsm_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE nlocsm_libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND nlocsm_py_test_env "LD_PRELOAD=${nlocsm_libasan}:${nlocsm_libstdcxx}"
         "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  add_test(NAME python_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest "${PROJECT_SOURCE_DIR}/tests/python" -q
                   -p no:cacheprovider
           WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  # COST: one of the longest entries (64 s under the sanitizers), declared last; without it a
  # fresh build's ctest -j2 starts it at the end and runs it alone on one core.
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${nlocsm_py_test_env}" TIMEOUT 900
                       COST 1000)
endif()
