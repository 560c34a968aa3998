cmake_minimum_required(VERSION 3.25)
project(dfcont VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# A missing dependency stops configure with the Debian package that provides it.
macro(dfcont_require pkg apt)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "dfcont needs ${pkg}: install the Debian package '${apt}' (apt-get install ${apt})")
  endif()
endmacro()

dfcont_require(Eigen3 libeigen3-dev NO_MODULE)
dfcont_require(SUNDIALS libsundials-dev)
dfcont_require(Boost libboost-program-options-dev COMPONENTS program_options)
# Tests and benches are for this tree's developers: a library consumer needs neither package.
option(DFCONT_TESTS "build the tests (GoogleTest)" ON)
option(DFCONT_BENCH "build the benchmarks (Google Benchmark)" ON)
if(DFCONT_TESTS)
  dfcont_require(GTest libgtest-dev)
endif()
if(DFCONT_BENCH)
  dfcont_require(benchmark libbenchmark-dev)
endif()
find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "dfcont needs pkg-config: install the Debian package 'pkg-config'")
endif()
pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
if(NOT IPOPT_FOUND)
  message(FATAL_ERROR "dfcont needs Ipopt: install the Debian package 'coinor-libipopt-dev'")
endif()
pkg_check_modules(MUPARSER QUIET IMPORTED_TARGET muparser)
if(NOT MUPARSER_FOUND)
  message(FATAL_ERROR "dfcont needs muParser: install the Debian package 'libmuparser-dev'")
endif()

find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  message(FATAL_ERROR "dfcont needs nlohmann/json: install the Debian package 'nlohmann-json3-dev'")
endif()

set(DFCONT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# ASan + UBSan for every target (CI runs the fast tests under it); aborts on the first report.
option(DFCONT_SANITIZE "build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer target for the case loader (clang only; implies the sanitizers).
option(DFCONT_FUZZ "build the libFuzzer target dfcont_fuzz_case (clang)" OFF)
if(DFCONT_SANITIZE OR DFCONT_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(DFCONT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DFCONT_FUZZ needs clang (apt-get install clang libclang-rt-14-dev; CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

file(GLOB_RECURSE DFCONT_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER DFCONT_SOURCES EXCLUDE REGEX "src/cli/main.cpp$")
# Static by default; -DBUILD_SHARED_LIBS=ON for a shared library.
option(BUILD_SHARED_LIBS "build libdfcont as a shared library" OFF)
add_library(dfcont ${DFCONT_SOURCES})
add_library(dfcont::dfcont ALIAS dfcont)
set_target_properties(dfcont PROPERTIES POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION})
# Shipped data the library falls back on (the default geometry table), installed beside it.
set_source_files_properties(src/elements/catalog.cpp PROPERTIES
  COMPILE_DEFINITIONS DFCONT_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/dfcont")
install(FILES cases/data/synthetic_wheelrail.csv DESTINATION ${CMAKE_INSTALL_DATADIR}/dfcont)
target_include_directories(dfcont PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(dfcont PRIVATE ${DFCONT_WARNINGS})
# The source tree is known to the library (the default geometry table) and to the tests and
# benches in this build; it is not exported to installed consumers.
target_compile_definitions(dfcont PUBLIC DFCONT_VERSION="${PROJECT_VERSION}"
  $<BUILD_INTERFACE:DFCONT_SOURCE_DIR="${PROJECT_SOURCE_DIR}">)
target_link_libraries(dfcont PUBLIC Eigen3::Eigen Boost::program_options
  SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunlinsoldense_shared PkgConfig::IPOPT PkgConfig::MUPARSER)
# Summaries are built in nlohmann/json (io::Json holds one) and read back by dfcont plot.
target_link_libraries(dfcont PUBLIC nlohmann_json::nlohmann_json)

# Studies over MPI ranks (mpirun -n N dfcont study ...): optional, so the default build stays lean.
option(DFCONT_MPI "build dfcont study with MPI (OpenMPI, libopenmpi-dev)" OFF)
if(DFCONT_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API is all dfcont calls
  find_package(MPI REQUIRED COMPONENTS CXX)
  # Only the study command sees mpi.h; the rest of the library compiles as without MPI. Its -I
  # comes first: Ipopt's include path holds MUMPS's sequential stand-in mpi.h.
  list(TRANSFORM MPI_CXX_INCLUDE_DIRS PREPEND "-I" OUTPUT_VARIABLE dfcont_mpi_includes)
  set_source_files_properties(src/cli/study_command.cpp PROPERTIES COMPILE_DEFINITIONS DFCONT_HAVE_MPI
    COMPILE_OPTIONS "${dfcont_mpi_includes}")
  target_link_libraries(dfcont PUBLIC ${MPI_CXX_LIBRARIES})
endif()

# The commit of the build, for the provenance of every summary.json: one generated source that
# every build rewrites only when HEAD moved (cmake/commit.cmake), so provenance is current after a
# commit without a reconfigure and a commit recompiles that one file (a compile definition would
# sit in the target's flags, on which every object depends).
set(DFCONT_COMMIT_SOURCE ${PROJECT_BINARY_DIR}/generated/build_commit.cpp)
add_custom_target(dfcont_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${DFCONT_COMMIT_SOURCE}
    -P ${PROJECT_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${DFCONT_COMMIT_SOURCE}
  COMMENT "dfcont: build commit" VERBATIM)
target_sources(dfcont PRIVATE ${DFCONT_COMMIT_SOURCE})
add_dependencies(dfcont dfcont_commit)

add_executable(dfcont_cli src/cli/main.cpp)
set_target_properties(dfcont_cli PROPERTIES OUTPUT_NAME dfcont)
target_compile_options(dfcont_cli PRIVATE ${DFCONT_WARNINGS})
# With MPI, libmpi loads before Ipopt's MUMPS, whose sequential build exports stand-ins for
# MPI_Init and friends that would otherwise win the symbol lookup.
target_link_libraries(dfcont_cli PRIVATE $<$<BOOL:${DFCONT_MPI}>:${MPI_CXX_LIBRARIES}> dfcont)

# Installed package: binary, library, headers, exported targets, config with version, so that
# find_package(dfcont 0.2 REQUIRED) and target_link_libraries(app PRIVATE dfcont::dfcont) work.
install(TARGETS dfcont dfcont_cli EXPORT dfcontTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The CLI's own header stays out: it is not part of the library's API.
install(DIRECTORY include/dfcont DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN cli EXCLUDE)
install(EXPORT dfcontTargets NAMESPACE dfcont:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dfcont)
configure_package_config_file(cmake/dfcontConfig.cmake.in ${PROJECT_BINARY_DIR}/dfcontConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dfcont)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dfcontConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dfcontConfig.cmake ${PROJECT_BINARY_DIR}/dfcontConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dfcont)

# The Python module (import dfcont): on when pybind11 and Debian's python3 with NumPy are found.
# Debian's interpreter is preferred to any other python3 on PATH (its pybind11 and NumPy are there).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
set(dfcont_python_default OFF)
if(pybind11_FOUND AND NOT DFCONT_FUZZ AND NOT DFCONT_SANITIZE)
  set(dfcont_python_default ON)
endif()
option(DFCONT_PYTHON "build the Python module dfcont (pybind11, python3-pybind11)" ${dfcont_python_default})
if(DFCONT_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "DFCONT_PYTHON needs pybind11: install the Debian packages 'python3-pybind11 python3-dev python3-numpy'")
  endif()
  add_subdirectory(python)
endif()

if(DFCONT_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DFCONT_BENCH)
  add_subdirectory(bench)
endif()
if(DFCONT_FUZZ)
  add_executable(dfcont_fuzz_case tests/fuzz/fuzz_case.cpp)
  target_link_libraries(dfcont_fuzz_case PRIVATE dfcont)
  target_link_options(dfcont_fuzz_case PRIVATE -fsanitize=fuzzer)
  # The other input languages: study files, point tables and profiles, the argument vector.
  set(fuzz_targets study table argv)
  foreach(target IN LISTS fuzz_targets)
    list(FIND fuzz_targets ${target} index)
    math(EXPR index "${index} + 1")
    add_executable(dfcont_fuzz_${target} tests/fuzz/fuzz_inputs.cpp)
    target_compile_definitions(dfcont_fuzz_${target} PRIVATE DFCONT_FUZZ_TARGET=${index})
    target_link_libraries(dfcont_fuzz_${target} PRIVATE dfcont)
    target_link_options(dfcont_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
