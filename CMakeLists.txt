cmake_minimum_required(VERSION 3.25)
project(dobshape VERSION 0.1.0 LANGUAGES CXX)

# C++20, g++ 12 (Debian 12). Warnings always on; -Werror when DOBSHAPE_WERROR is ON
# (the Makefile turns it on when CI=true).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(_werror_default OFF)
if(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  set(_werror_default ON)
endif()
option(DOBSHAPE_WERROR "Treat warnings as errors" ${_werror_default})
option(DOBSHAPE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(DOBSHAPE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wdouble-promotion -Wformat=2)
if(DOBSHAPE_WERROR)
  list(APPEND DOBSHAPE_WARNINGS -Werror)
endif()
if(DOBSHAPE_SANITIZE)
  # -fno-sanitize-recover=all: every UBSan finding aborts, so it fails its test.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # Clang's pointer-overflow check reports Eigen 3.4's zero-size views of empty matrices
    # ("applying non-zero offset 16 to null pointer", Eigen/src/Core/Block.h:374, e.g.
    # MatrixXd(3, 0).middleRows(2, 1)), as in the spec fuzzer's build (fuzz/spec_fuzzer.cpp).
    # g++ 12 does not flag that pattern (checked), so the g++ build keeps the check.
    add_compile_options(-fno-sanitize=pointer-overflow)
  endif()
endif()

# Use ccache when the machine has it (optional; not a dependency). -DDOBSHAPE_CCACHE=OFF builds
# without it on a machine that has it (as a machine without it would: precompiled headers on).
# (-DDOBSHAPE_CCACHE=DOBSHAPE_CCACHE-NOTFOUND does not: find_program searches again for a value
# ending in -NOTFOUND.)
find_program(DOBSHAPE_CCACHE ccache)
if(DOBSHAPE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${DOBSHAPE_CCACHE})
endif()

# Precompiled headers (README "Build times"): parsing Eigen, Catch2, nlohmann-json and the
# standard headers costs about 6 s of user time per test unit and 4 s per library unit (g++ 12,
# -O3); a precompiled header is parsed once per target. Default: on without a compiler cache,
# off with one. GCC's .gch is not byte-reproducible (two runs on the same header differ) and
# ccache hashes it into every unit that includes it, so with ccache every new build tree (a new
# worktree, make clean) would miss the cache for all those units; with ccache the repeated
# builds are served by the cache instead.
if(DOBSHAPE_CCACHE)
  set(_pch_default OFF)
else()
  set(_pch_default ON)
endif()
option(DOBSHAPE_PCH "Precompiled headers for Eigen, the standard library, nlohmann-json and Catch2" ${_pch_default})
if(DOBSHAPE_PCH AND DOBSHAPE_CCACHE)
  # Asked for with ccache anyway: ccache uses a .gch only with this sloppiness.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros
      ${DOBSHAPE_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Catch2 2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 QUIET CONFIG)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# --- the synthesis library: one folder per concept under src/ -------------------
# Two archives along the layers (README "Layout"): dobshape_core holds core/ up to
# robust/, sim/, verify/ and report/, everything the paper's case study and its generators use;
# dobshape adds io/ and export/ (design specs, result files, the design report, firmware export),
# which only the CLI, the tests and the benchmarks use, and links dobshape_core. So make figures
# compiles neither io/ nor export/ (README "Build times"). An installed consumer links
# dobshape::dobshape and gets both.
file(GLOB_RECURSE DOBSHAPE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
file(GLOB DOBSHAPE_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/io/*.cpp ${CMAKE_SOURCE_DIR}/src/export/*.cpp)
list(REMOVE_ITEM DOBSHAPE_SOURCES ${DOBSHAPE_IO_SOURCES})
add_library(dobshape_core STATIC ${DOBSHAPE_SOURCES})
add_library(dobshape::dobshape_core ALIAS dobshape_core)
add_library(dobshape STATIC ${DOBSHAPE_IO_SOURCES})
add_library(dobshape::dobshape ALIAS dobshape)
target_link_libraries(dobshape PUBLIC dobshape_core)
# The figure style figures/style.gp, compiled in for `dobshape report` (its scripts must not need
# the repository at run time), so that the paper figures and the report share one style file.
file(READ ${CMAKE_SOURCE_DIR}/figures/style.gp DOBSHAPE_STYLE_GP)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/figures/style.gp)
configure_file(${CMAKE_SOURCE_DIR}/src/io/figure_style.cpp.in ${CMAKE_BINARY_DIR}/generated/figure_style.cpp @ONLY)
target_sources(dobshape PRIVATE ${CMAKE_BINARY_DIR}/generated/figure_style.cpp)
# Headers as "synthesis/loop_shaping.hpp": src/ in the build tree, include/dobshape installed.
target_include_directories(dobshape_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
                                                $<INSTALL_INTERFACE:include/dobshape>)
target_compile_features(dobshape_core PUBLIC cxx_std_20)
target_link_libraries(dobshape_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(dobshape_core PRIVATE ${DOBSHAPE_WARNINGS})
target_compile_options(dobshape PRIVATE ${DOBSHAPE_WARNINGS})
# Eigen's own headers trip -Wold-style-cast etc.; mark them as system headers. (Build tree
# only: an installed consumer gets them from the imported Eigen3::Eigen, which CMake treats as
# system headers anyway.)
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(dobshape_core SYSTEM PUBLIC $<BUILD_INTERFACE:${_eigen_inc}>)

# Unity build (README "Build times"): the units of one concept are compiled as one translation
# unit, so Eigen's products and expression templates that they share are instantiated once per
# group instead of once per file. Groups are listed by hand (UNITY_BUILD_MODE GROUP); a file in no
# group, such as a new one, is compiled on its own. Not grouped: the decompositions
# (linalg/dense_*.cpp, instantiated once each and built side by side), the μ units
# (robust/mu_*.cpp), synthesis/dob.cpp and io/*.cpp (changed often; a file-local name that
# collides with another file of its group would break the grouped build only), and the folders
# of one file. The files of one group must not define the same file-local name twice: shared
# constants come from core/numeric.hpp through using-declarations. -DDOBSHAPE_UNITY=OFF
# compiles every file on its own (both configurations build warning-free).
option(DOBSHAPE_UNITY "Compile the library's units of one concept as one translation unit" ON)
set(DOBSHAPE_UNITY_GROUPS
  "riccati:linalg/balance linalg/care linalg/dare linalg/lyapunov linalg/schur"
  "lti:lti/abscissa lti/discretize lti/gramians lti/interconnect lti/state_space lti/transfer_function"
  "analysis:analysis/dob_analysis analysis/freqresp analysis/frequency_grid analysis/hinf_norm analysis/low_frequency_match analysis/reduction"
  "synthesis:synthesis/classical_dob synthesis/loop_shaping synthesis/loop_shaping_discrete synthesis/ncf synthesis/ncf_discrete"
  "export:export/firmware export/sos"
  "robstab:robust/robstab robust/uncertainty"
  "sim:sim/disturbance sim/sampled_data")
if(DOBSHAPE_UNITY)
  set_target_properties(dobshape_core dobshape PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  foreach(_group IN LISTS DOBSHAPE_UNITY_GROUPS)
    string(REPLACE ":" ";" _group "${_group}")
    list(GET _group 0 _gname)
    list(GET _group 1 _gfiles)
    string(REPLACE " " ";" _gfiles "${_gfiles}")
    foreach(_f IN LISTS _gfiles)
      if(NOT EXISTS ${CMAKE_SOURCE_DIR}/src/${_f}.cpp)
        message(FATAL_ERROR "DOBSHAPE_UNITY_GROUPS: src/${_f}.cpp does not exist (group ${_gname})")
      endif()
      set_source_files_properties(${CMAKE_SOURCE_DIR}/src/${_f}.cpp PROPERTIES UNITY_GROUP ${_gname})
    endforeach()
  endforeach()
endif()

# Optimization by need (README "Build times"): Release is -O3 where the run time is spent (the
# decompositions, Riccati and Lyapunov solvers, frequency response and H-infinity norm, the
# synthesis, the mu upper bound, the simulation: -O2 there costs 15 to 35 % in make bench), -O2
# for code whose run time is negligible or spent in those: the case study, the generators and
# the ledger (driver code), and the library's units listed here. -O2 compiles them 10 to 20 %
# faster; every generator's output is byte-identical (compared) and make bench is unchanged
# within noise (README). lti/hidden_modes.cpp, report/ledger.cpp and verify/checks.cpp were
# tried at -O2 too and stay at -O3: the CLI's design benchmark moved. Ungrouped files only: a
# source file with COMPILE_OPTIONS leaves its unity group.
set(DOBSHAPE_O2_BY_NEED $<$<CONFIG:Release>:-O2>)
set_source_files_properties(
  ${CMAKE_SOURCE_DIR}/src/robust/mu_lower.cpp      # mu lower bounds: a few % of a mu sweep (perf)
  ${CMAKE_SOURCE_DIR}/src/robust/mu_lower_scalar.cpp
  PROPERTIES COMPILE_OPTIONS "${DOBSHAPE_O2_BY_NEED}")

# --- the paper's case study, defined once -----------------------------------------
file(GLOB DOBSHAPE_PAPER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/paper_repro/lib/*.cpp)
add_library(dobshape_paper STATIC ${DOBSHAPE_PAPER_SOURCES})
target_include_directories(dobshape_paper PUBLIC ${CMAKE_SOURCE_DIR}/paper_repro/lib)
target_link_libraries(dobshape_paper PUBLIC dobshape_core)
target_compile_options(dobshape_paper PRIVATE ${DOBSHAPE_WARNINGS} ${DOBSHAPE_O2_BY_NEED})
target_compile_definitions(dobshape_paper PUBLIC
  DOBSHAPE_PAPER_DIR="${CMAKE_SOURCE_DIR}/paper_repro")

# --- one generator program per figure / table (paper_repro/gen_*.cpp) -----------------
file(GLOB DOBSHAPE_GENERATORS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/paper_repro/gen_*.cpp)
foreach(src ${DOBSHAPE_GENERATORS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dobshape_paper)
  target_compile_options(${name} PRIVATE ${DOBSHAPE_WARNINGS} ${DOBSHAPE_O2_BY_NEED})
endforeach()

# The ledger checker: merges the generators' claims and compares verdicts.
add_executable(ledger ${CMAKE_SOURCE_DIR}/paper_repro/ledger_main.cpp)
target_link_libraries(ledger PRIVATE dobshape_paper)
target_compile_options(ledger PRIVATE ${DOBSHAPE_WARNINGS} ${DOBSHAPE_O2_BY_NEED})

# What make figures builds, as one target: built in one make invocation, so -j2 links the
# generators side by side and the library's dependencies are checked once, not once per
# generator (CMake's top-level Makefile builds the targets of one --target list one by one).
add_custom_target(figure_programs)
set(_figure_programs ledger)
foreach(src ${DOBSHAPE_GENERATORS})
  get_filename_component(name ${src} NAME_WE)
  list(APPEND _figure_programs ${name})
endforeach()
add_dependencies(figure_programs ${_figure_programs})

# --- tests: Catch2 2.13 through CTest ------------------------------------------------
enable_testing()
file(GLOB DOBSHAPE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
add_executable(dobshape_tests ${DOBSHAPE_TEST_SOURCES})
target_link_libraries(dobshape_tests PRIVATE dobshape_paper dobshape Catch2::Catch2)
target_compile_options(dobshape_tests PRIVATE ${DOBSHAPE_WARNINGS})
# Catch2's own main (the test runner, no test code) at -O1: 37 s of user time instead of 56 s
# at -O3 (README "Build times"); the test units themselves stay at -O3.
set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/main.cpp PROPERTIES COMPILE_OPTIONS "-O1")
# Unity build of the tests (README "Build times"): the test files are compiled in batches of
# DOBSHAPE_TEST_BATCH, so that Catch2's and Eigen's templates they share are instantiated once
# per batch. Constants the files share come from tests/test_constants.hpp (a using-declaration
# may be repeated, a definition may not); file-local helpers have names of their own.
# -DDOBSHAPE_TEST_UNITY=OFF compiles each file alone (both build warning-free).
option(DOBSHAPE_TEST_UNITY "Compile the test files in batches (unity build)" ON)
set(DOBSHAPE_TEST_BATCH 6 CACHE STRING "Test files per unity batch")
if(DOBSHAPE_TEST_UNITY)
  set_target_properties(dobshape_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${DOBSHAPE_TEST_BATCH})
  # Catch2's main defines CATCH_CONFIG_MAIN and is built at -O1: alone.
  set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/main.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
list(APPEND CMAKE_MODULE_PATH ${Catch2_DIR})
include(Catch)
catch_discover_tests(dobshape_tests)
# The library's layers include one way only (core -> linalg -> lti -> analysis/synthesis ->
# robust/sim/verify/report -> io/export -> cli; tests/layers_check.cmake, README "Layout").
add_test(NAME layers_check
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/tests/layers_check.cmake)

# --- benchmarks (make bench), never timed tests -------------------------------------
file(GLOB DOBSHAPE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
add_executable(dobshape_bench ${DOBSHAPE_BENCH_SOURCES})
target_link_libraries(dobshape_bench PRIVATE dobshape_paper dobshape)
target_compile_options(dobshape_bench PRIVATE ${DOBSHAPE_WARNINGS})
# Optional: SLICOT's AB13MD as the timing reference of bench/bench_mu.cpp (Debian libslicot-dev).
# Never needed by the library, the tests or the figures; without it the bench prints the
# recorded reference instead.
find_library(DOBSHAPE_SLICOT_LIB NAMES slicot)
if(DOBSHAPE_SLICOT_LIB)
    target_compile_definitions(dobshape_bench PRIVATE DOBSHAPE_HAVE_SLICOT=1)
    target_link_libraries(dobshape_bench PRIVATE ${DOBSHAPE_SLICOT_LIB})
endif()

# --- precompiled headers (the option and the launcher: see the top) -------------------
if(DOBSHAPE_PCH)
  set(_pch_std <algorithm> <cmath> <complex> <limits> <string> <vector>)
  target_precompile_headers(dobshape_core PRIVATE <Eigen/Dense> ${_pch_std})
  target_precompile_headers(dobshape PRIVATE <Eigen/Dense> <nlohmann/json.hpp> ${_pch_std})
  target_precompile_headers(dobshape_paper PRIVATE <Eigen/Dense> <nlohmann/json.hpp> ${_pch_std})
  # The generators and the ledger have the case study's flags: they reuse its header, which is
  # built at the start of the build beside the library's units (a header of their own was built
  # only after the case study, with one core idle, and every generator waited for it).
  target_precompile_headers(ledger REUSE_FROM dobshape_paper)
  foreach(src ${DOBSHAPE_GENERATORS})
    get_filename_component(name ${src} NAME_WE)
    target_precompile_headers(${name} REUSE_FROM dobshape_paper)
  endforeach()
  target_precompile_headers(dobshape_tests PRIVATE <catch2/catch.hpp> <Eigen/Dense> <nlohmann/json.hpp> ${_pch_std})
  # Catch2's main defines CATCH_CONFIG_MAIN before it includes catch.hpp, and is built at -O1.
  set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()

# --- command line tool ---------------------------------------------------------------
find_package(CLI11 CONFIG REQUIRED)
add_executable(dobshape_cli ${CMAKE_SOURCE_DIR}/cli/dobshape_main.cpp)
set_target_properties(dobshape_cli PROPERTIES OUTPUT_NAME dobshape)
target_link_libraries(dobshape_cli PRIVATE dobshape CLI11::CLI11)
target_compile_options(dobshape_cli PRIVATE ${DOBSHAPE_WARNINGS})
# The CLI test runs the built binary on the bad-spec corpus; the benchmark spawns it.
target_compile_definitions(dobshape_tests PRIVATE DOBSHAPE_CLI_PATH="$<TARGET_FILE:dobshape_cli>"
                           DOBSHAPE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_definitions(dobshape_bench PRIVATE DOBSHAPE_CLI_PATH="$<TARGET_FILE:dobshape_cli>"
                           DOBSHAPE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(dobshape_tests dobshape_cli)
add_dependencies(dobshape_bench dobshape_cli)
# Installed with the project: the CLI, the library and its headers (include/dobshape/<concept>/,
# used as -I<prefix>/include/dobshape; Eigen and nlohmann-json come from the system), and the
# library as a CMake package (find_package(dobshape) -> dobshape::dobshape) and for pkg-config.
install(TARGETS dobshape_cli RUNTIME DESTINATION bin)
install(TARGETS dobshape dobshape_core EXPORT dobshapeTargets ARCHIVE DESTINATION lib)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/src/ DESTINATION include/dobshape FILES_MATCHING PATTERN "*.hpp"
        PATTERN "*_detail.hpp" EXCLUDE)
include(CMakePackageConfigHelpers)
set(DOBSHAPE_CMAKE_DIR lib/cmake/dobshape)
install(EXPORT dobshapeTargets NAMESPACE dobshape:: DESTINATION ${DOBSHAPE_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/dobshapeConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/dobshapeConfig.cmake INSTALL_DESTINATION ${DOBSHAPE_CMAKE_DIR})
# 0.x: SameMajorVersion, so a 0.2 would accept a request for 0.1; the API is not frozen yet.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/dobshapeConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/dobshapeConfig.cmake ${CMAKE_BINARY_DIR}/dobshapeConfigVersion.cmake
        DESTINATION ${DOBSHAPE_CMAKE_DIR})
configure_file(${CMAKE_SOURCE_DIR}/cmake/dobshape.pc.in ${CMAKE_BINARY_DIR}/dobshape.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/dobshape.pc DESTINATION lib/pkgconfig)
# The installed tree on its own: install into a scratch prefix under the build tree, run the CLI
# from there, and build a consumer project against it with find_package(dobshape) and with
# pkg-config (tests/install/install_check.cmake, tests/install/consumer/).
find_program(DOBSHAPE_PKG_CONFIG NAMES pkg-config pkgconf REQUIRED)
add_test(NAME install_check
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DPREFIX=${CMAKE_BINARY_DIR}/install-check -DCXX=${CMAKE_CXX_COMPILER}
                 -DLAUNCHER=${DOBSHAPE_CCACHE} -DPKG_CONFIG=${DOBSHAPE_PKG_CONFIG}
                 -P ${CMAKE_SOURCE_DIR}/tests/install/install_check.cmake)
# --- end command line tool -----------------------------------------------------------

# --- sanitizers: test and CLI targets ------------------------------------------------
# GCC's manual notes that sanitizers raise the rate of false -Wmaybe-uninitialized warnings.
# Observed with g++ 12 at -O1 -fsanitize=address,undefined in libstdc++'s <regex>
# (std::function inside regex_automaton.h, pulled in by Catch2's main, tests/main.cpp); the
# library and the case study (dobshape, dobshape_paper) compile clean with it fatal and keep it so.
if(DOBSHAPE_SANITIZE)
  target_compile_options(dobshape_tests PRIVATE -Wno-error=maybe-uninitialized)
  target_compile_options(dobshape_cli PRIVATE -Wno-error=maybe-uninitialized)
endif()
# --- end sanitizers -----------------------------------------------------------------
