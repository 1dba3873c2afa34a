# layers_check.cmake: the library's folders include one way only (CTest test layers_check).
#
#   cmake -DSOURCE_DIR=<source> -P layers_check.cmake
#
# The layers, lowest first (a folder may include its own layer and the layers below it, never
# one above; folders of one layer may include each other):
#   0 core
#   1 linalg                       matrices only
#   2 lti                          the model: state space, transfer functions, Gramians, discretization
#   3 analysis synthesis
#   4 robust sim verify report
#   5 io export
#   6 cli
# Every #include "<folder>/..." in src/<folder>/ and cli/ is checked; a folder under src/ that is
# not in the table fails too, so a new concept gets a layer when it is added.
if(NOT DEFINED SOURCE_DIR)
  message(FATAL_ERROR "layers_check: -DSOURCE_DIR=... is required")
endif()

set(_layers "core" "linalg" "lti" "analysis synthesis" "robust sim verify report" "io export" "cli")
set(_rank 0)
foreach(_layer IN LISTS _layers)
  string(REPLACE " " ";" _dirs "${_layer}")
  foreach(_d IN LISTS _dirs)
    set(rank_${_d} ${_rank})
  endforeach()
  math(EXPR _rank "${_rank} + 1")
endforeach()

set(_bad "")
file(GLOB _src_dirs LIST_DIRECTORIES true RELATIVE "${SOURCE_DIR}/src" "${SOURCE_DIR}/src/*")
foreach(_d IN LISTS _src_dirs)
  if(IS_DIRECTORY "${SOURCE_DIR}/src/${_d}" AND NOT DEFINED rank_${_d})
    string(APPEND _bad "\n  src/${_d}/ has no layer (add it to tests/layers_check.cmake and the README's Layout)")
  endif()
endforeach()

file(GLOB_RECURSE _files RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/src/*.hpp" "${SOURCE_DIR}/src/*.cpp"
     "${SOURCE_DIR}/cli/*.hpp" "${SOURCE_DIR}/cli/*.cpp")
set(_n 0)
foreach(_f IN LISTS _files)
  if(_f MATCHES "^src/([^/]+)/")
    set(_own "${CMAKE_MATCH_1}")
  else()
    set(_own "cli")
  endif()
  if(NOT DEFINED rank_${_own})
    continue()  # reported above
  endif()
  file(STRINGS "${SOURCE_DIR}/${_f}" _incs REGEX "^[ \t]*#[ \t]*include[ \t]*\"[^\"/]+/")
  foreach(_line IN LISTS _incs)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"/]+)/.*" "\\1" _dep "${_line}")
    math(EXPR _n "${_n} + 1")
    if(DEFINED rank_${_dep} AND rank_${_dep} GREATER rank_${_own})
      string(APPEND _bad "\n  ${_f} (layer ${rank_${_own}}, ${_own}) includes ${_dep}/ (layer ${rank_${_dep}}): ${_line}")
    endif()
  endforeach()
endforeach()

if(_n EQUAL 0)
  message(FATAL_ERROR "layers_check: no #include \"<folder>/...\" found under ${SOURCE_DIR}/src: wrong SOURCE_DIR?")
endif()
if(_bad)
  message(FATAL_ERROR "layers_check: includes that go up a layer (core -> linalg -> lti -> analysis/synthesis -> robust/sim/verify/report -> io/export -> cli):${_bad}")
endif()
message(STATUS "layers_check: ${_n} includes checked, all one-way")
