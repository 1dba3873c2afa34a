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
#include <utility>
#include <vector>

#include "report/ledger.hpp"

namespace dobshape::paper {

/// Numbers and short texts for a figure script, written as gnuplot assignments
/// (`name = 1.2345678901234567`, `name_text = "..."`) to DATA/NAME.gp by
/// GeneratorContext::write_gp_vars(); the script reads them with `load dat('NAME.gp')`, so
/// every number a figure annotates comes from the generator, none is typed in a script.
class GnuplotVars {
public:
    /// A number, written with 17 significant digits (round trip).
    GnuplotVars& set(const std::string& name, double v);
    /// A text (the script prints it as it is; double quotes and backslashes are escaped).
    GnuplotVars& set_text(const std::string& name, const std::string& text);
    /// The assignments, one a line.
    std::string str() const;

private:
    std::vector<std::pair<std::string, std::string>> lines_;
};

struct GeneratorContext {
    std::string data_dir;  ///< where the generator writes its data files (exists)
    report::ClaimSet claims;
    /// data_dir + "/" + name
    std::string data_path(const std::string& name) const { return data_dir + "/" + name; }
    /// Writes a text file atomically under data_dir.
    void write_data(const std::string& name, const std::string& text) const;
    /// Writes DATA/name (e.g. "fig7_labels.gp") with the gnuplot assignments of \p vars.
    void write_gp_vars(const std::string& name, const GnuplotVars& vars) const;
};

/// v with `digits` digits after the decimal point (printf "%.*f"), for ledger notes.
std::string fixed(double v, int digits);
/// v with `digits` significant digits (printf "%.*g"), for ledger notes.
std::string sig(double v, int digits);

/// Parses the command line, runs body, writes the claims. Returns the process exit status.
int run_generator(int argc, char** argv, const std::string& name, const std::function<void(GeneratorContext&)>& body);

}  // namespace dobshape::paper
