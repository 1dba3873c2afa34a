#pragma once
/// \file io_error.hpp
/// \brief The third error type beside those of error.hpp: a file that cannot be read or
///        written (full disk, closed stdout, missing folder, permissions, ...). The `dobshape`
///        command line maps it to exit status 3 (2: bad input, 1: numerical failure).
///        Kept out of error.hpp so that the numerical code, which never does I/O, does not
///        depend on it.
#include <stdexcept>

namespace dobshape {

/// A file that cannot be read or written. The message names the file.
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace dobshape
