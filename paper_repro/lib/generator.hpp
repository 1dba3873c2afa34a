#pragma once
/// \file generator.hpp
/// \brief Common command line and error handling of the figure generators.
///
/// Every generator is run as `gen_NAME --data DIR --claims FILE`: it writes its data files
/// under DIR and its ledger rows to FILE. Errors follow the project's policy: a message on
/// stderr and exit status 2 (bad input) or 1 (numerical failure); the claims file is only
/// written (atomically) when the generator completed.
#include <functional>
#include <string>

#include "report/ledger.hpp"

namespace dobshape::paper {

struct GeneratorContext {
    std::string data_dir;  ///< where the generator writes its data files (exists)
    report::ClaimSet claims;
    /// data_dir + "/" + name
    std::string data_path(const std::string& name) const { return data_dir + "/" + name; }
    /// Writes a text file atomically under data_dir.
    void write_data(const std::string& name, const std::string& text) const;
};

/// v with `digits` digits after the decimal point (printf "%.*f"), for ledger notes.
std::string fixed(double v, int digits);
/// v with `digits` significant digits (printf "%.*g"), for ledger notes.
std::string sig(double v, int digits);

/// Parses the command line, runs body, writes the claims. Returns the process exit status.
int run_generator(int argc, char** argv, const std::string& name, const std::function<void(GeneratorContext&)>& body);

}  // namespace dobshape::paper
