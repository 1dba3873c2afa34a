// Benchmark runner for `make bench`: runs every registered benchmark (or those named on
// the command line), prints a table and writes the JSON file given by --out.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench.hpp"

namespace dobshape::bench {
std::vector<Entry>& registry() {
    static std::vector<Entry> r;
    return r;
}
}  // namespace dobshape::bench

int main(int argc, char** argv) {
    using clock = std::chrono::steady_clock;
    std::string out;
    std::vector<std::string> only;
    double min_seconds = 0.5;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--out" && i + 1 < argc) {
            out = argv[++i];
        } else if (a == "--min-seconds" && i + 1 < argc) {
            min_seconds = std::stod(argv[++i]);
        } else if (a == "--help") {
            std::cout << "usage: dobshape_bench [--out FILE] [--min-seconds S] [NAME...]\n";
            return 0;
        } else {
            only.push_back(a);
        }
    }
    auto& reg = dobshape::bench::registry();
    std::sort(reg.begin(), reg.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    nlohmann::json j = nlohmann::json::object();
    std::printf("%-24s %14s %8s\n", "benchmark", "median [s]", "runs");
    for (const auto& e : reg) {
        if (!only.empty() && std::find(only.begin(), only.end(), e.name) == only.end()) continue;
        std::vector<double> t;
        const auto start = clock::now();
        e.body();  // warm-up, not recorded
        while (t.size() < 5 || (std::chrono::duration<double>(clock::now() - start).count() < min_seconds &&
                                t.size() < 100000)) {
            const auto t0 = clock::now();
            e.body();
            t.push_back(std::chrono::duration<double>(clock::now() - t0).count());
        }
        std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
        const double med = t[t.size() / 2];
        j[e.name] = {{"median_s", med}, {"runs", t.size()}};
        std::printf("%-24s %14.6g %8zu\n", e.name.c_str(), med, t.size());
    }
    if (!out.empty()) {
        const std::string tmp = out + ".tmp";
        {
            std::ofstream f(tmp);
            if (!f) {
                std::cerr << "dobshape_bench: cannot write " << tmp << "\n";
                return 2;
            }
            f << j.dump(2) << "\n";
        }
        if (std::rename(tmp.c_str(), out.c_str()) != 0) {
            std::cerr << "dobshape_bench: cannot rename " << tmp << " to " << out << "\n";
            return 2;
        }
    }
    return 0;
}
