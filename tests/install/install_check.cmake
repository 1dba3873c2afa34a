# install_check.cmake: the installed tree works on its own.
#
#   cmake -DBUILD_DIR=<build> -DSOURCE_DIR=<source> -DPREFIX=<tmp prefix> -DCXX=<c++ compiler>
#         -DPKG_CONFIG=<pkg-config> [-DLAUNCHER=<ccache>] -P install_check.cmake
#
# Installs the build into PREFIX (a fresh directory under the build tree), then runs the
# installed CLI from there: `dobshape --help` and `dobshape design paper_repro/paper_spec.json`,
# checking their exit codes, that the design result is JSON with the Q-filter of Eq. (10), and
# that the library and its headers were installed. Then the library as a package: the consumer
# project tests/install/consumer/ is configured with -DCMAKE_PREFIX_PATH=PREFIX
# (find_package(dobshape) -> dobshape::dobshape), built and run, and its main.cpp is compiled
# and run a second time with the flags of `pkg-config --cflags --libs dobshape` from
# PREFIX/lib/pkgconfig. Fails (FATAL_ERROR) at the first problem.
foreach(var BUILD_DIR SOURCE_DIR PREFIX CXX PKG_CONFIG)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_check: -D${var}=... is required")
  endif()
endforeach()

file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_check: cmake --install failed (${rc}):\n${out}\n${err}")
endif()

set(cli "${PREFIX}/bin/dobshape")
foreach(f "${cli}" "${PREFIX}/lib/libdobshape.a" "${PREFIX}/lib/libdobshape_core.a" "${PREFIX}/include/dobshape/synthesis/dob.hpp"
          "${PREFIX}/include/dobshape/lti/state_space.hpp" "${PREFIX}/lib/cmake/dobshape/dobshapeConfig.cmake"
          "${PREFIX}/lib/cmake/dobshape/dobshapeConfigVersion.cmake" "${PREFIX}/lib/cmake/dobshape/dobshapeTargets.cmake"
          "${PREFIX}/lib/pkgconfig/dobshape.pc")
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "install_check: ${f} was not installed")
  endif()
endforeach()

# Run from a directory outside the build and source trees' bin folders: the installed binary
# must not need them (the spec path is given explicitly).
execute_process(COMMAND "${cli}" --help WORKING_DIRECTORY "${PREFIX}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "design")
  message(FATAL_ERROR "install_check: '${cli} --help' exited ${rc}:\n${out}\n${err}")
endif()

set(result "${PREFIX}/paper_design.json")
execute_process(COMMAND "${cli}" design "${SOURCE_DIR}/paper_repro/paper_spec.json" --out "${result}"
                WORKING_DIRECTORY "${PREFIX}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_check: '${cli} design paper_spec.json' exited ${rc}:\n${out}\n${err}")
endif()
file(READ "${result}" json)
string(JSON q_order ERROR_VARIABLE jerr GET "${json}" q_order)
if(jerr OR NOT q_order MATCHES "^[0-9]+$")
  message(FATAL_ERROR "install_check: the design result has no integer q_order (${jerr})")
endif()

# A bad spec must still be rejected with exit code 2 (InvalidArgument) by the installed binary.
execute_process(COMMAND "${cli}" design "${SOURCE_DIR}/tests/bad_specs/missing_plant.json"
                WORKING_DIRECTORY "${PREFIX}" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "install_check: a bad spec gave exit code ${rc}, expected 2")
endif()

# The library as a package. The consumer is built without optimization (-O0): this checks
# that it compiles, links and runs against the installed tree, and keeps the test fast.
set(launcher "")
if(DEFINED LAUNCHER AND LAUNCHER AND NOT LAUNCHER MATCHES "NOTFOUND$")
  set(launcher "${LAUNCHER}")
endif()
set(consumer_src "${SOURCE_DIR}/tests/install/consumer")
set(consumer_bin "${PREFIX}/consumer-build")
# The consumer's output is checked, not only its exit code: it prints gamma_min and compares it
# with the closed form itself (exit 1 on a mismatch).
function(check_consumer what exe)
  execute_process(COMMAND "${exe}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "gamma_min [0-9.]+ closed_form [0-9.]+" OR NOT out MATCHES "consumer: ok")
    message(FATAL_ERROR "install_check: the ${what} consumer exited ${rc}:\n${out}\n${err}")
  endif()
endfunction()

execute_process(COMMAND "${CMAKE_COMMAND}" -S "${consumer_src}" -B "${consumer_bin}"
                        "-DCMAKE_PREFIX_PATH=${PREFIX}" "-DCMAKE_CXX_COMPILER=${CXX}"
                        "-DCMAKE_CXX_COMPILER_LAUNCHER=${launcher}" -DCMAKE_BUILD_TYPE= "-DCMAKE_CXX_FLAGS=-O0"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_check: configuring the consumer with find_package(dobshape) failed (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${consumer_bin}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_check: building the find_package(dobshape) consumer failed (${rc}):\n${out}\n${err}")
endif()
check_consumer("find_package(dobshape)" "${consumer_bin}/consumer")

# pkg-config: only the installed dobshape.pc (PKG_CONFIG_PATH) and the system's eigen3.pc and
# nlohmann_json.pc.
set(ENV{PKG_CONFIG_PATH} "${PREFIX}/lib/pkgconfig")
execute_process(COMMAND "${PKG_CONFIG}" --cflags --libs dobshape RESULT_VARIABLE rc OUTPUT_VARIABLE flags
                ERROR_VARIABLE err OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_check: pkg-config --cflags --libs dobshape failed (${rc}): ${err}")
endif()
separate_arguments(flags UNIX_COMMAND "${flags}")
set(pc_exe "${PREFIX}/consumer-pkg-config")
execute_process(COMMAND ${launcher} "${CXX}" -std=c++20 -O0 "${consumer_src}/main.cpp" ${flags} -o "${pc_exe}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_check: compiling the consumer with pkg-config's flags failed (${rc}):\n${out}\n${err}")
endif()
check_consumer("pkg-config" "${pc_exe}")
message(STATUS "install_check: ${PREFIX} ok (q_order ${q_order}; find_package and pkg-config consumers built and run)")
