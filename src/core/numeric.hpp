#pragma once
/// \file numeric.hpp
/// \brief Floating-point constants shared by the library's units.
///
/// One definition, so that the units which use them can be compiled together in one
/// translation unit (the unity build, README "Build times"): a file brings a constant in with
/// a using-declaration (`using numeric::kEps;`), which, unlike a definition, may be repeated.
#include <limits>

namespace dobshape::numeric {

/// Machine epsilon of double, 2^-52: the unit of the tolerances written as a multiple of
/// eps times a conditioning estimate.
inline constexpr double kEps = std::numeric_limits<double>::epsilon();

}  // namespace dobshape::numeric
