#pragma once
/// \file error.hpp
/// \brief The project's single error policy.
///
/// Two exception types, nothing else is thrown on purpose by the library:
///  - InvalidArgument: the caller passed something malformed (empty or non-finite
///    coefficients, mismatched dimensions, gamma factor < 1, ...). Command-line tools
///    map it to exit status 2.
///  - NumericalFailure: the input is well formed but the mathematics has no answer
///    (no stabilizing Riccati solution, imaginary-axis eigenvalues of a Hamiltonian,
///    unstable system passed where a stable one is required, ...). Exit status 1.
/// Solvers that can fail also return a result struct with `ok` and `failure` so a
/// caller can inspect diagnostics without exceptions; the high-level synthesis
/// routines turn a failed result into NumericalFailure with the reason.
#include <stdexcept>
#include <string>

namespace dobshape {

/// Malformed input. The message names the offending argument or field.
class InvalidArgument : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

/// Well-formed input for which the computation has no (reliable) answer.
class NumericalFailure : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace dobshape
