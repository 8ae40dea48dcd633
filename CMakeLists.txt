cmake_minimum_required(VERSION 3.22)
project(demcal VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Portable by default: the binary runs on any x86-64 machine; the hot kernels (the contact laws'
# SIMD blocks, the PIV correlation) are compiled three times, for x86-64-v4 (AVX-512), v3 (AVX2 +
# FMA) and the baseline, and the loader picks the one the CPU runs (core/dispatch.hpp).
# DEMCAL_NATIVE=ON instead builds everything for the build machine's CPU only.
option(DEMCAL_NATIVE "Optimise for the build machine's CPU only (-march=native; the binary may not run elsewhere)" OFF)
option(DEMCAL_PYTHON "Build the Python module demcal (pybind11), if pybind11 and Python's headers are found" ON)
option(DEMCAL_TESTS "Build the tests" ON)
option(DEMCAL_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(DEMCAL_MPI "Distribute batches of evaluations (sweep, sensitivity) over MPI ranks, if OpenMPI is found" ON)

# -Wno-psabi: the B-spline lanes return GCC vectors (piv/bspline.hpp), inlined, never across an ABI boundary
add_compile_options(-Wall -Wextra -Wno-unknown-pragmas -Wno-psabi)
# sqrt without the errno branch: same results, lets the compiler schedule the square roots freely.
add_compile_options(-fno-math-errno)
# No fused multiply-adds: a*b+c rounds twice, as written, whichever clone of a kernel the CPU runs
# (an FMA-capable clone would otherwise round once), so a run gives the same bits on every x86-64
# machine.
add_compile_options(-ffp-contract=off)
if(DEMCAL_NATIVE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-march=native)
  add_compile_definitions(DEMCAL_NATIVE_BUILD=1)
endif()
# The static libraries also go into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# No -ffast-math: results must be reproducible and IEEE-conforming.

find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GSL REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# Debian's libnlopt-cxx-dev: the C++ build of NLopt (nlopt.hpp); its CMake config shares the C
# library's package name, so the library is looked up directly.
find_library(NLOPT_CXX_LIBRARY nlopt_cxx REQUIRED)
find_path(NLOPT_INCLUDE_DIR nlopt.hpp REQUIRED)

# DEMCAL_VERSION (version + git describe) is regenerated at every build, so outputs name the
# commit they came from.
add_custom_target(demcal_version ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${CMAKE_BINARY_DIR}/generated/version.hpp -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.hpp)

# The core: std + OpenMP only (no file, image or optimiser headers).
add_library(demcal_core STATIC
  src/walls/wall.cpp
  src/neighbor/neighbor_list.cpp
  src/sim/simulation.cpp
  src/sim/force_kernels.cpp
  src/sim/insertion.cpp
  src/sim/contacts.cpp
  src/sim/replicate.cpp
  src/contact/registry.cpp
  src/core/evaluation.cpp
  src/core/replaced_file.cpp
  src/core/dispatch.cpp
  src/core/memory.cpp
)
target_include_directories(demcal_core PUBLIC src)
target_link_libraries(demcal_core PUBLIC OpenMP::OpenMP_CXX)

# The embedded default job is compiled in from its TOML file.
set(DEMCAL_DEFAULT_SCENE ${CMAKE_SOURCE_DIR}/experiments/default/trapdoor_small.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DEMCAL_DEFAULT_SCENE})
file(READ ${DEMCAL_DEFAULT_SCENE} DEMCAL_DEFAULT_SCENE_TEXT)
configure_file(src/io/default_scene.cpp.in ${CMAKE_BINARY_DIR}/generated/default_scene.cpp @ONLY)
# ... and the default calibration (`demcal calibrate` without a config, README command 1).
set(DEMCAL_DEFAULT_STUDY ${CMAKE_SOURCE_DIR}/experiments/lifting_cylinder/calibrate_mu_r.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DEMCAL_DEFAULT_STUDY})
file(READ ${DEMCAL_DEFAULT_STUDY} DEMCAL_DEFAULT_STUDY_TEXT)
configure_file(src/engine/default_study.cpp.in ${CMAKE_BINARY_DIR}/generated/default_study.cpp @ONLY)

# Measurements of what the lab measures (GSL for fits).
add_library(demcal_measure STATIC
  src/measure/angle_of_repose.cpp
  src/measure/contact_stats.cpp
  src/measure/displacement_grid.cpp
  src/measure/field_shape.cpp
  src/measure/strain.cpp
  src/measure/void_ratio.cpp
  src/measure/measurements.cpp
)
target_include_directories(demcal_measure PUBLIC src)
target_link_libraries(demcal_measure PUBLIC demcal_core GSL::gsl)

# The virtual lab tests (experiments/<test>/).
add_library(demcal_experiments STATIC
  experiments/experiment.cpp
  experiments/lifting_cylinder/lifting_cylinder.cpp
  experiments/sinkhole_trapdoor/sinkhole.cpp
)
target_include_directories(demcal_experiments PUBLIC . src PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(demcal_experiments PUBLIC demcal_measure)
add_dependencies(demcal_experiments demcal_version)

# Objectives: one file per misfit, and their registry.
add_library(demcal_objectives STATIC
  objectives/piv_field.cpp
  objectives/registry.cpp
  objectives/objective.cpp
)
target_include_directories(demcal_objectives PUBLIC . src)
target_link_libraries(demcal_objectives PUBLIC demcal_core demcal_measure)

# Image correlation (GeoPIV-RG style): the only OpenCV user.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(demcal_piv STATIC
  src/piv/image.cpp
  src/piv/bspline.cpp
  src/piv/correlate.cpp
  src/piv/sequence.cpp
  src/piv/scale.cpp
  src/piv/render.cpp
  src/piv/pile_photo.cpp
)
target_include_directories(demcal_piv PUBLIC src PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(demcal_piv PUBLIC demcal_core demcal_measure PRIVATE ${OpenCV_LIBS} Eigen3::Eigen)
# The contact laws' block path without trapping math: it may then compute both sides of a law's
# selects in every lane (a division or square root whose result a lane does not take), which the
# AVX2 clone needs to vectorise at all (GCC if-converts such a select only with masked arithmetic,
# which AVX-512 has and AVX2 lacks; issue 29). Values are unchanged: the flag only lets the
# compiler ignore floating-point exceptions, which demcal neither enables nor reads.
set_source_files_properties(src/contact/registry.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
set_source_files_properties(src/piv/correlate.cpp src/calib/sensitivity.cpp src/calib/minimum_fit.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

# Calibration (the only NLopt user), sensitivity designs (GSL's Sobol sequence) and batches of
# evaluations (threads, and MPI ranks where OpenMPI is found: the only MPI user).
add_library(demcal_calib STATIC
  src/calib/optimiser.cpp
  src/calib/sensitivity.cpp
  src/calib/batch.cpp
  src/calib/root_fit.cpp
  src/calib/size_bridge.cpp
  src/calib/stage_chain.cpp
  src/calib/minimum_fit.cpp
  src/calib/ensemble.cpp
)
target_include_directories(demcal_calib PUBLIC src PRIVATE ${NLOPT_INCLUDE_DIR})
target_link_libraries(demcal_calib PUBLIC demcal_core ${NLOPT_CXX_LIBRARY} GSL::gsl PRIVATE Eigen3::Eigen)
if(DEMCAL_MPI)
  find_package(MPI COMPONENTS C)
endif()
if(MPI_C_FOUND)
  target_link_libraries(demcal_calib PUBLIC MPI::MPI_C)
  # the C API only (OpenMPI and MPICH otherwise pull in their deprecated C++ bindings)
  target_compile_definitions(demcal_calib PRIVATE DEMCAL_HAVE_MPI OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  message(STATUS "demcal: MPI batches enabled (${MPI_C_LIBRARY_VERSION_STRING})")
  set(DEMCAL_HAVE_MPI ON)
else()
  message(STATUS "demcal: built without MPI (batches run on the threads of one process)")
  set(DEMCAL_HAVE_MPI OFF)
endif()

# I/O: the only HDF5 and TOML user.
add_library(demcal_io STATIC
  ${CMAKE_BINARY_DIR}/generated/default_scene.cpp
  src/io/hdf5_file.cpp
  src/io/checkpoint.cpp
  src/io/snapshot.cpp
  src/io/paraview.cpp
  src/io/scene_config.cpp
  src/io/evaluation_log.cpp
  src/io/plot.cpp
  src/io/report_doc.cpp
  src/io/piv_import.cpp
  src/io/liggghts_export.cpp
  src/io/field_reader.cpp
  src/io/csv_table.cpp
  src/io/realisations_reader.cpp
  src/io/optimiser_reader.cpp
)
target_include_directories(demcal_io PUBLIC src ${HDF5_INCLUDE_DIRS} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(demcal_io PUBLIC demcal_core demcal_measure demcal_objectives demcal_calib ${HDF5_C_LIBRARIES} tomlplusplus::tomlplusplus
                      PkgConfig::CAIRO PkgConfig::MATIO)
add_dependencies(demcal_io demcal_version)

# The study runner: every method a study file can be run with (engine/runner.hpp), the multi-seed
# evaluator and packing store, the search loop, and every file a run writes. A library, so that
# the command line, the Python module (demcal.run_study) and the tests run the same studies.
add_library(demcal_engine STATIC
  ${CMAKE_BINARY_DIR}/generated/default_study.cpp
  src/engine/study_config.cpp
  src/engine/sinkhole_case.cpp
  src/engine/evaluator.cpp
  src/engine/piv_config.cpp
  src/engine/joint_study.cpp
  src/engine/engine.cpp
  src/engine/grid_fit.cpp
  src/engine/search.cpp
  src/engine/report.cpp
  src/engine/runner.cpp
  src/engine/output_dir.cpp
  src/engine/batch_study.cpp
  src/engine/stages_run.cpp
  src/engine/size_bridge_run.cpp
  src/engine/stage_chain_run.cpp
  src/engine/joint_run.cpp
  src/engine/sensitivity_run.cpp
  src/engine/scaling_run.cpp
  src/engine/case_run.cpp
  src/engine/case_ensemble.cpp
  src/engine/case_measures.cpp
  src/engine/campaign.cpp
  src/engine/campaign_plan.cpp
  src/engine/campaign_report.cpp
  src/engine/case_outputs.cpp
  src/engine/case_report.cpp
  src/engine/scene_run.cpp
  src/engine/piv_run.cpp
  src/engine/aor_run.cpp
  src/engine/inputs_run.cpp
  src/engine/export_run.cpp
)
target_include_directories(demcal_engine PUBLIC . src PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(demcal_engine PUBLIC Eigen3::Eigen demcal_experiments demcal_objectives demcal_calib demcal_io
                      demcal_piv demcal_measure)
add_dependencies(demcal_engine demcal_version)

# `demcal bench`: the standard scene and its timing.
add_library(demcal_bench STATIC bench/standard_scene.cpp bench/bench_command.cpp)
target_include_directories(demcal_bench PUBLIC . src)
target_link_libraries(demcal_bench PUBLIC demcal_engine demcal_io)
# Eigen's AVX-512 paths trip a false -Wmaybe-uninitialized in GCC 12 headers
set_source_files_properties(src/engine/stages_run.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

add_executable(demcal src/app/main.cpp)
target_include_directories(demcal PRIVATE . src)
target_link_libraries(demcal PRIVATE demcal_bench demcal_engine CLI11::CLI11)

# The Python module `demcal` (src/python/module.cpp), built into build/<preset>/python. Debian's
# interpreter is preferred: python3-numpy and python3-optuna install into it (a pyenv or venv
# python3 earlier on PATH would not see them); -DPython_EXECUTABLE=... chooses another.
if(DEMCAL_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 CONFIG)
  endif()
endif()
if(DEMCAL_PYTHON AND pybind11_FOUND)
  pybind11_add_module(demcal_python MODULE NO_EXTRAS src/python/module.cpp)
  set_target_properties(demcal_python PROPERTIES OUTPUT_NAME demcal LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_include_directories(demcal_python PRIVATE . src ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(demcal_python PRIVATE demcal_engine demcal_io demcal_experiments demcal_calib)
  add_dependencies(demcal_python demcal_version)
  message(STATUS "demcal: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")
  set(DEMCAL_HAVE_PYTHON ON)
else()
  message(STATUS "demcal: no Python module (needs pybind11-dev and python3-dev)")
  set(DEMCAL_HAVE_PYTHON OFF)
endif()

# cmake --install: the binary, the Python module (into the interpreter's site-packages layout
# under the prefix, e.g. ~/.local/lib/python3.11/site-packages), the example configs.
include(GNUInstallDirs)
install(TARGETS demcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(DEMCAL_HAVE_PYTHON)
  set(DEMCAL_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
      CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
  install(TARGETS demcal_python LIBRARY DESTINATION ${DEMCAL_PYTHON_INSTALL_DIR})
endif()
install(DIRECTORY experiments/ DESTINATION ${CMAKE_INSTALL_DATADIR}/demcal/experiments
        FILES_MATCHING PATTERN "*.toml" PATTERN "*.sh" PATTERN "*.md" PATTERN "*.csv" PATTERN "*.py"
                       PATTERN "*.png")
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/demcal/examples)
install(FILES LICENSE README.md CITATION.cff CHANGELOG.md docs/manual.md docs/inputs.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(DEMCAL_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE DEMCAL_TEST_SOURCES CONFIGURE_DEPENDS tests/*.test.cpp)
  add_executable(demcal_tests ${DEMCAL_TEST_SOURCES})
  target_include_directories(demcal_tests PRIVATE . src tests)
  target_link_libraries(demcal_tests PRIVATE demcal_engine demcal_io demcal_experiments demcal_objectives demcal_calib demcal_piv GTest::gtest_main)
  target_compile_definitions(demcal_tests PRIVATE DEMCAL_EXE="$<TARGET_FILE:demcal>")
  target_include_directories(demcal_tests PRIVATE ${OpenCV_INCLUDE_DIRS})  # tests write images in other formats
  target_link_libraries(demcal_tests PRIVATE ${OpenCV_LIBS})
  add_dependencies(demcal_tests demcal)
  if(DEMCAL_HAVE_MPI)
    target_compile_definitions(demcal_tests PRIVATE DEMCAL_TESTS_HAVE_MPI=1 DEMCAL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  include(GoogleTest)
  # ctest runs one test per core (-j nproc). The test presets (CMakePresets.json) give each test one
  # OpenMP thread by default (OMP_NUM_THREADS=1) and passive waiting, so that a test that asks for two
  # threads never spins against another test process.
  gtest_discover_tests(demcal_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT
                       "DEMCAL_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  # Every kernel clone vectorised at its width (objdump of the binary); skipped (77) without clones.
  add_test(NAME isa.clone_width COMMAND bash ${CMAKE_SOURCE_DIR}/tests/isa/check_clone_width.sh $<TARGET_FILE:demcal>)
  set_tests_properties(isa.clone_width PROPERTIES SKIP_RETURN_CODE 77)
  # ParaView's reader on every XDMF file demcal writes; skipped (77) where pvpython is absent.
  add_test(NAME paraview.load COMMAND bash ${CMAKE_SOURCE_DIR}/tests/paraview/check_paraview.sh $<TARGET_FILE:demcal>)
  set_tests_properties(paraview.load PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "OMP_NUM_THREADS=1")
  if(DEMCAL_HAVE_PYTHON)
    # The module's tests (tests/python, unittest) with the module's interpreter, and the install
    # check: cmake --install into a temporary prefix, then the binary and the module from there.
    add_test(NAME python.module COMMAND ${Python_EXECUTABLE} -m unittest discover -s ${CMAKE_SOURCE_DIR}/tests/python -p "test_*.py" -v)
    set_tests_properties(python.module PROPERTIES ENVIRONMENT
                         "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DEMCAL_SOURCE_DIR=${CMAKE_SOURCE_DIR};DEMCAL_EXE=$<TARGET_FILE:demcal>")
    add_test(NAME install.prefix COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install/check_install.sh ${CMAKE_BINARY_DIR} ${Python_EXECUTABLE})
  endif()
endif()

if(DEMCAL_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(demcal_microbench bench/contact_kernel.bench.cpp bench/piv.bench.cpp bench/evaluation_log.bench.cpp
                                 bench/div_sqrt.bench.cpp)
  target_include_directories(demcal_microbench PRIVATE src)
  target_link_libraries(demcal_microbench PRIVATE demcal_core demcal_piv demcal_io demcal_calib benchmark::benchmark_main)
  # the memory limit of this machine (a STREAM-like triad), for results/bench/profile.md
  add_executable(demcal_stream bench/stream_triad.cpp)
  target_link_libraries(demcal_stream PRIVATE OpenMP::OpenMP_CXX)
endif()
