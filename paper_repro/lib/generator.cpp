#include "generator.hpp"

#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>

#include "core/error.hpp"

namespace dobshape::paper {

std::string fixed(double v, int digits) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

std::string sig(double v, int digits) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    return b;
}

GnuplotVars& GnuplotVars::set(const std::string& name, double v) {
    char b[64];
    if (std::isfinite(v))
        std::snprintf(b, sizeof b, "%.17g", v);
    else
        std::snprintf(b, sizeof b, "NaN");
    lines_.emplace_back(name, b);
    return *this;
}

GnuplotVars& GnuplotVars::set_text(const std::string& name, const std::string& text) {
    std::string q = "\"";
    for (char c : text) {
        if (c == '"' || c == '\\') q += '\\';
        if (c == '\n') {
            q += "\\n";
            continue;
        }
        q += c;
    }
    lines_.emplace_back(name, q + "\"");
    return *this;
}

std::string GnuplotVars::str() const {
    std::string s = "# written by the generator: numbers for the figure script (gnuplot assignments)\n";
    for (const auto& [n, v] : lines_) s += n + " = " + v + "\n";
    return s;
}

void GeneratorContext::write_gp_vars(const std::string& name, const GnuplotVars& vars) const {
    write_data(name, vars.str());
}

void GeneratorContext::write_data(const std::string& name, const std::string& text) const {
    report::write_file_atomically(data_path(name), text);
}

int run_generator(int argc, char** argv, const std::string& name, const std::function<void(GeneratorContext&)>& body) {
#if defined(__GLIBC__)
    // The simulations allocate and free signal buffers of a few MB each (400 000 samples at
    // 40 kHz). glibc serves blocks that large from mmap and unmaps them on free, so every
    // simulation faulted its pages in again: a third of gen_disturbance_sweep's run time and half
    // of gen_fig6's was the kernel's (README "Build times"). Kept in the heap instead: blocks up
    // to 32 MB (the largest threshold glibc accepts on 64-bit) from the heap, trimmed above 1 GB.
    // Where the memory comes from changes no number (the outputs are byte-identical).
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
#endif
    GeneratorContext ctx;
    std::string claims_path;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--data" && i + 1 < argc) {
            ctx.data_dir = argv[++i];
        } else if (a == "--claims" && i + 1 < argc) {
            claims_path = argv[++i];
        } else if (a == "--help" || a == "-h") {
            std::cout << "usage: " << name << " --data DIR --claims FILE\n"
                      << "  writes data files under DIR and ledger rows (JSON) to FILE\n";
            return 0;
        } else {
            std::cerr << name << ": unknown argument '" << a << "' (see --help)\n";
            return 2;
        }
    }
    if (ctx.data_dir.empty() || claims_path.empty()) {
        std::cerr << name << ": --data DIR and --claims FILE are required (see --help)\n";
        return 2;
    }
    try {
        std::filesystem::create_directories(ctx.data_dir);
        body(ctx);
        ctx.claims.write(claims_path);
    } catch (const InvalidArgument& e) {
        std::cerr << name << ": invalid input: " << e.what() << "\n";
        return 2;
    } catch (const NumericalFailure& e) {
        std::cerr << name << ": numerical failure: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << name << ": error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}

}  // namespace dobshape::paper
