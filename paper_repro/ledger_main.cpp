// ledger: merges the generators' claim files into build/ledger.json and build/ledger.md,
// prints the table, and (unless --no-fail) exits 1 when a row that must pass fails (kinds
// invariant, input, calibrated) or a computed verdict differs from the expected verdict
// recorded beside the claim. Verdicts are in the words of each row's kind
// (report::verdict_words); only rows of kind "paper" count as reproduction claims.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "report/ledger.hpp"

namespace fs = std::filesystem;
using dobshape::report::Claim;

namespace {

std::string fmt(double v) {
    if (!std::isfinite(v)) return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string cmp_symbol(const Claim& c) {
    switch (c.comparison) {
        case dobshape::report::Comparison::Within: return "±";
        case dobshape::report::Comparison::AtMost: return "≤ +";
        case dobshape::report::Comparison::AtLeast: return "≥ −";
    }
    return "±";
}

std::string md_escape(std::string s) {
    std::string out;
    for (char ch : s) {
        if (ch == '|') out += "\\|";
        else if (ch == '\n') out += ' ';
        else out += ch;
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    std::string claims_dir, out_dir;
    bool no_fail = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--claims" && i + 1 < argc) claims_dir = argv[++i];
        else if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
        else if (a == "--no-fail") no_fail = true;
        else if (a == "--help") {
            std::cout << "usage: ledger --claims DIR --out DIR [--no-fail]\n";
            return 0;
        } else {
            std::cerr << "ledger: unknown argument '" << a << "'\n";
            return 2;
        }
    }
    if (claims_dir.empty() || out_dir.empty()) {
        std::cerr << "ledger: --claims DIR and --out DIR are required\n";
        return 2;
    }
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(claims_dir, ec))
        if (e.path().extension() == ".json") files.push_back(e.path());
    if (ec) {
        std::cerr << "ledger: cannot read " << claims_dir << ": " << ec.message() << "\n";
        return 2;
    }
    std::sort(files.begin(), files.end());
    std::vector<Claim> claims;
    std::vector<std::string> origin;
    try {
        for (const auto& f : files) {
            std::ifstream in(f);
            const auto j = nlohmann::json::parse(in);
            for (const auto& c : j.at("claims")) {
                claims.push_back(dobshape::report::claim_from_json(c));
                origin.push_back(f.stem().string());
            }
        }
    } catch (const std::exception& e) {
        std::cerr << "ledger: malformed claims file: " << e.what() << "\n";
        return 2;
    }
    int problems = 0;
    std::vector<std::string> messages;
    for (std::size_t i = 0; i < claims.size(); ++i)
        for (std::size_t k = i + 1; k < claims.size(); ++k)
            if (claims[i].id == claims[k].id) {
                messages.push_back("duplicate id '" + claims[i].id + "' (" + origin[i] + ", " + origin[k] + ")");
                ++problems;
            }
    nlohmann::json arr = nlohmann::json::array();
    std::ostringstream md;
    md << "| id | kind | source | quantity | paper | reproduced | tolerance | verdict | expected | note |\n"
       << "|---|---|---|---|---|---|---|---|---|---|\n";
    std::printf("%-34s %-13s %-12s %-12s %-14s %-28s %s\n", "id", "kind", "paper", "reproduced", "tolerance", "verdict",
                "status");
    for (const auto& c : claims) {
        const std::string v = dobshape::report::verdict(c);
        arr.push_back(dobshape::report::to_json(c));
        std::string status = "ok";
        if (dobshape::report::must_pass(c.kind) && !dobshape::report::passes(c)) {
            status = c.kind == "invariant" ? "INVARIANT FAILS" : "MUST PASS, FAILS";
            messages.push_back(c.kind + " '" + c.id + "' fails: " + fmt(c.reproduced) + " vs " + fmt(c.paper) + " " +
                               cmp_symbol(c) + fmt(c.tolerance));
            ++problems;
        } else if (v != c.expected_verdict) {
            status = "UNEXPECTED";
            messages.push_back("claim '" + c.id + "': expected '" + c.expected_verdict + "', calculated '" + v +
                               "' (paper " + fmt(c.paper) + ", reproduced " + fmt(c.reproduced) + ")");
            ++problems;
        }
        std::printf("%-34s %-13s %-12s %-12s %-14s %-28s %s\n", c.id.c_str(), c.kind.c_str(), fmt(c.paper).c_str(),
                    fmt(c.reproduced).c_str(), (cmp_symbol(c) + fmt(c.tolerance)).c_str(), v.c_str(), status.c_str());
        md << "| `" << c.id << "` | " << c.kind << " | " << md_escape(c.source) << " | " << md_escape(c.quantity)
           << (c.unit.empty() ? "" : " [" + c.unit + "]") << " | " << fmt(c.paper) << " | " << fmt(c.reproduced) << " | "
           << cmp_symbol(c) << fmt(c.tolerance) << " (" << md_escape(c.tolerance_reason) << ") | **" << v << "** | "
           << c.expected_verdict << " | " << md_escape(c.note) << " |\n";
    }
    try {
        dobshape::report::write_file_atomically(out_dir + "/ledger.json", nlohmann::json{{"claims", arr}}.dump(2) + "\n");
        dobshape::report::write_file_atomically(out_dir + "/ledger.md", md.str());
    } catch (const std::exception& e) {
        std::cerr << "ledger: " << e.what() << "\n";
        return 2;
    }
    // Counts per kind: rows, and rows whose verdict is the kind's pass word.
    std::map<std::string, std::pair<std::size_t, std::size_t>> per_kind;
    for (const auto& c : claims) {
        auto& k = per_kind[c.kind];
        ++k.first;
        if (dobshape::report::passes(c)) ++k.second;
    }
    std::printf("\n%zu rows; wrote %s/ledger.json and %s/ledger.md\n", claims.size(), out_dir.c_str(), out_dir.c_str());
    for (const auto& kind : dobshape::report::kinds()) {
        const auto it = per_kind.find(kind);
        if (it == per_kind.end()) continue;
        const auto w = dobshape::report::verdict_words(kind);
        std::printf("  %-13s %3zu rows: %3zu %s, %3zu %s%s\n", kind.c_str(), it->second.first, it->second.second,
                    w.pass.c_str(), it->second.first - it->second.second, w.fail.c_str(),
                    dobshape::report::counts_as_reproduction(kind) ? "  (the reproduction claims)" : "");
    }
    for (const auto& m : messages) std::fprintf(stderr, "ledger: %s\n", m.c_str());
    if (claims.empty()) {
        std::fprintf(stderr, "ledger: no claims found in %s\n", claims_dir.c_str());
        return no_fail ? 0 : 1;
    }
    if (problems > 0 && !no_fail) {
        std::fprintf(stderr, "ledger: %d problem(s): expected vs calculated differ\n", problems);
        return 1;
    }
    return 0;
}
