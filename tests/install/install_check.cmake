# install_check.cmake: the installed tree works on its own (issue 7).
#
#   cmake -DBUILD_DIR=<build> -DSOURCE_DIR=<source> -DPREFIX=<tmp prefix> -P install_check.cmake
#
# Installs the build into PREFIX (a fresh directory under the build tree), then runs the
# installed CLI from there: `dobshape --help` and `dobshape design paper_repro/paper_spec.json`,
# checking their exit codes, that the design result is JSON with the Q-filter of Eq. (10), and
# that the library and its headers were installed. Fails (FATAL_ERROR) at the first problem.
foreach(var BUILD_DIR SOURCE_DIR PREFIX)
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
foreach(f "${cli}" "${PREFIX}/lib/libdobshape.a" "${PREFIX}/include/dobshape/synthesis/dob.hpp"
          "${PREFIX}/include/dobshape/lti/state_space.hpp")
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
message(STATUS "install_check: ${PREFIX} ok (q_order ${q_order})")
