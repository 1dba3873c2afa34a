#pragma once
/// \file test_constants.hpp
/// \brief Constants the test files share, defined once: the test units are compiled together
///        (CMake's unity build, README "Build times"), and a file-local definition repeated in
///        two files of one batch would not compile. A file brings a constant in with a
///        using-declaration, which may be repeated.
#include <limits>
#include <numbers>
#include <string>

#include "core/numeric.hpp"

namespace dobshape::test {

using numeric::kEps;  ///< machine epsilon of double, 2^-52
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = std::numbers::pi;

/// The source tree and the built CLI (compile definitions of dobshape_tests, CMakeLists.txt).
inline const std::string kSrc = DOBSHAPE_SOURCE_DIR;
inline const std::string kCli = DOBSHAPE_CLI_PATH;
/// SLICOT's example data and printed results (tests/data/slicot/).
inline const std::string kSlicotData = kSrc + "/tests/data/slicot/";

}  // namespace dobshape::test
