cmake_minimum_required(VERSION 3.18)
project(msflow VERSION 0.1.0 LANGUAGES CXX)

# The core is plain C++17 with Eigen; the Python module is built for Debian's /usr/bin/python3, the
# interpreter YADE runs, with Boost.Python as YADE itself uses.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the interpreter YADE runs")
find_package(Python3 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module)
find_package(Boost 1.74 REQUIRED COMPONENTS python311 numpy311)

add_library(msflow_core STATIC
  pkg/Parameters.cpp pkg/Walls.cpp pkg/CellGrid.cpp pkg/CandidateLists.cpp pkg/Membership.cpp pkg/StrainFit.cpp
  pkg/SolidFraction.cpp pkg/PressureLaw.cpp pkg/DarcyExchange.cpp pkg/ImplicitDarcy.cpp pkg/WettedArea.cpp
  pkg/PoreForce.cpp pkg/PaperPoreForce.cpp pkg/ConsistentPoreForce.cpp pkg/WorkPoreForce.cpp pkg/FluidCore.cpp pkg/FluidSpring.cpp
  pkg/RandomPacking.cpp pkg/NetworkHomogenization.cpp pkg/BackgroundStep.cpp pkg/SphereRadius.cpp
  pkg/Cavitation.cpp pkg/SpatialOrder.cpp pkg/RelativeMotion.cpp
  pkg/CellVolumeConstraint.cpp pkg/Partition.cpp)
target_include_directories(msflow_core PUBLIC pkg)
target_link_libraries(msflow_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX Threads::Threads)

# The Python package is assembled in the build tree (build/python/msflow) so tests run before installing.
set(MSFLOW_PY_BUILD ${CMAKE_BINARY_DIR}/python/msflow)
Python3_add_library(_core MODULE pkg/python/CoreModule.cpp)
target_link_libraries(_core PRIVATE msflow_core Boost::python311 Boost::numpy311)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MSFLOW_PY_BUILD})
file(GLOB MSFLOW_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/py/msflow/*.py)
add_custom_target(msflow_py ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${MSFLOW_PY_BUILD}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${MSFLOW_PY_SOURCES} ${MSFLOW_PY_BUILD}
  DEPENDS ${MSFLOW_PY_SOURCES})

execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE MSFLOW_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(MSFLOW_INSTALL_DIR ${MSFLOW_SITE}/msflow CACHE PATH "where Debian's python3 (and so yade) imports msflow from")
install(TARGETS _core LIBRARY DESTINATION ${MSFLOW_INSTALL_DIR})
install(FILES ${MSFLOW_PY_SOURCES} DESTINATION ${MSFLOW_INSTALL_DIR})

enable_testing()
find_package(GTest REQUIRED)
file(GLOB MSFLOW_CPP_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cpp/*.cpp)
add_executable(msflow_cpp_tests ${MSFLOW_CPP_TESTS})
target_link_libraries(msflow_cpp_tests PRIVATE msflow_core GTest::gtest GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(msflow_cpp_tests PROPERTIES ENVIRONMENT OMP_NUM_THREADS=2)

add_test(NAME python_core_tests
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/py)
set_tests_properties(python_core_tests PROPERTIES ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")

# Tests that need a YADE scene run inside YADE itself, one ctest entry per file so that `ctest -j` runs them
# side by side (tools/test.sh). COST starts the longest first; one OpenMP thread each, as the cores are shared.
find_program(YADE_EXECUTABLE yade REQUIRED)
file(GLOB MSFLOW_YADE_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/yade/test_*.py)
set(MSFLOW_YADE_TEST_COST test_triaxial 400 test_graded 200 test_specimen 150 test_comparison 120 test_stiff_fluid 90
    test_analytic_suite 80 test_consolidation 50)
foreach(file ${MSFLOW_YADE_TESTS})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME yade_${name}
           COMMAND ${YADE_EXECUTABLE} -n -x ${CMAKE_SOURCE_DIR}/tests/yade/run_pytest.py -q ${file})
  list(FIND MSFLOW_YADE_TEST_COST ${name} at)
  set(cost 30)
  if(at GREATER -1)
    math(EXPR at "${at} + 1")
    list(GET MSFLOW_YADE_TEST_COST ${at} cost)
  endif()
  set_tests_properties(yade_${name} PROPERTIES ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OMP_NUM_THREADS=1"
                       TIMEOUT 1500 COST ${cost})
endforeach()
