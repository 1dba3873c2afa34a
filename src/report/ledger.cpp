#include "report/ledger.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "core/error.hpp"
#include "core/io_error.hpp"

namespace dobshape::report {

const std::vector<std::string>& kinds() {
    static const std::vector<std::string> k{"paper", "invariant", "forensics", "reconstructed", "input", "calibrated"};
    return k;
}

VerdictWords verdict_words(const std::string& kind) {
    if (kind == "paper") return {"reproduced", "not reproduced"};
    if (kind == "invariant") return {"holds", "fails"};
    if (kind == "forensics") return {"hypothesis fits", "does not fit (not adopted)"};
    if (kind == "reconstructed") return {"met", "not met"};
    if (kind == "input") return {"input as printed", "input differs"};
    if (kind == "calibrated") return {"calibrated", "calibration missed"};
    throw InvalidArgument("ledger: unknown row kind '" + kind + "'");
}

bool counts_as_reproduction(const std::string& kind) { return kind == "paper"; }

bool must_pass(const std::string& kind) { return kind == "invariant" || kind == "input" || kind == "calibrated"; }

bool passes(const Claim& c) {
    bool ok = false;
    if (std::isfinite(c.reproduced) && std::isfinite(c.paper) && c.tolerance >= 0.0) {
        switch (c.comparison) {
            case Comparison::Within: ok = std::abs(c.reproduced - c.paper) <= c.tolerance; break;
            case Comparison::AtMost: ok = c.reproduced <= c.paper + c.tolerance; break;
            case Comparison::AtLeast: ok = c.reproduced >= c.paper - c.tolerance; break;
        }
    }
    return ok;
}

std::string verdict(const Claim& c) {
    const VerdictWords w = verdict_words(c.kind);
    return passes(c) ? w.pass : w.fail;
}

void validate(const Claim& c) {
    if (c.id.empty()) throw InvalidArgument("ledger: claim without id");
    VerdictWords w;
    try {
        w = verdict_words(c.kind);
    } catch (const InvalidArgument&) {
        throw InvalidArgument("ledger: claim '" + c.id + "' has unknown kind '" + c.kind + "'");
    }
    if (must_pass(c.kind) && c.expected_verdict != w.pass)
        throw InvalidArgument("ledger: claim '" + c.id + "' of kind '" + c.kind + "' must expect '" + w.pass + "'");
    if (c.expected_verdict != w.pass && c.expected_verdict != w.fail)
        throw InvalidArgument("ledger: claim '" + c.id + "' of kind '" + c.kind + "' needs expected_verdict '" + w.pass +
                              "' or '" + w.fail + "', not '" + c.expected_verdict + "'");
}

std::string to_string(Comparison c) {
    switch (c) {
        case Comparison::Within: return "within";
        case Comparison::AtMost: return "at_most";
        case Comparison::AtLeast: return "at_least";
    }
    return "within";
}

Comparison comparison_from_string(const std::string& s) {
    if (s == "within") return Comparison::Within;
    if (s == "at_most") return Comparison::AtMost;
    if (s == "at_least") return Comparison::AtLeast;
    throw InvalidArgument("ledger: unknown comparison '" + s + "'");
}

static nlohmann::json number(double v) {
    // JSON has no NaN/Inf: write them as null so the file stays valid.
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json to_json(const Claim& c) {
    return {{"id", c.id},
            {"source", c.source},
            {"quantity", c.quantity},
            {"unit", c.unit},
            {"paper", number(c.paper)},
            {"reproduced", number(c.reproduced)},
            {"tolerance", number(c.tolerance)},
            {"tolerance_reason", c.tolerance_reason},
            {"comparison", to_string(c.comparison)},
            {"kind", c.kind},
            {"verdict", verdict(c)},
            {"passes", passes(c)},
            {"expected_verdict", c.expected_verdict},
            {"note", c.note}};
}

static double num_or_nan(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

Claim claim_from_json(const nlohmann::json& j) {
    Claim c;
    c.id = j.at("id").get<std::string>();
    c.source = j.value("source", "");
    c.quantity = j.value("quantity", "");
    c.unit = j.value("unit", "");
    c.paper = num_or_nan(j.at("paper"));
    c.reproduced = num_or_nan(j.at("reproduced"));
    c.tolerance = num_or_nan(j.at("tolerance"));
    c.tolerance_reason = j.value("tolerance_reason", "");
    c.comparison = comparison_from_string(j.value("comparison", "within"));
    c.kind = j.value("kind", "paper");
    c.expected_verdict = j.at("expected_verdict").get<std::string>();
    c.note = j.value("note", "");
    validate(c);
    return c;
}

void ClaimSet::add(Claim c) {
    validate(c);
    for (const auto& o : claims_)
        if (o.id == c.id) throw InvalidArgument("ledger: duplicate claim id '" + c.id + "'");
    claims_.push_back(std::move(c));
}

void ClaimSet::write(const std::string& path) const {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& c : claims_) arr.push_back(to_json(c));
    write_file_atomically(path, nlohmann::json{{"claims", arr}}.dump(2) + "\n");
}

void write_file_atomically(const std::string& path, const std::string& text) {
    // A unique temporary file in the target's folder (mkstemp), so concurrent writers of the
    // same path never share it and the final rename(2) stays within one file system (atomic:
    // readers see the old file or a complete new one, never a mixture).
    const std::filesystem::path target(path);
    if (target.filename().empty()) throw IoError("'" + path + "': not a file name (ends with '/')");
    std::string base = ".";  // built by appends: g++ 12 -O2 warns (-Wrestrict, a false positive) on "." + s + "..."
    base += target.filename().string();
    base += ".tmpXXXXXX";
    std::string tmpl = (target.parent_path() / base).string();
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    const int fd = ::mkstemp(name.data());
    if (fd < 0) {
        const int e = errno;
        throw IoError("cannot write '" + path + "': cannot create a temporary file beside it: " + std::strerror(e));
    }
    const std::string tmp(name.data());
    auto give_up = [&](const std::string& what, int e) {
        ::unlink(tmp.c_str());
        throw IoError(what + ": " + std::strerror(e));
    };
    // mkstemp creates the file 0600; give it the permissions of an ordinary new file
    // (0666 minus the umask, as std::ofstream would). Reading the umask sets it for a moment:
    // not thread-safe, and no caller writes from several threads (none in src/, paper_repro/, cli/).
    const mode_t mask = ::umask(0);
    ::umask(mask);
    if (::fchmod(fd, 0666 & ~mask) != 0) {
        const int e = errno;
        ::close(fd);
        give_up("cannot write '" + path + "': cannot set the permissions of its temporary file", e);
    }
    const char* p = text.data();
    std::size_t left = text.size();
    while (left > 0) {
        const ssize_t w = ::write(fd, p, left);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            const int e = w < 0 ? errno : EIO;
            ::close(fd);
            give_up("cannot write '" + path + "'", e);
        }
        p += w;
        left -= static_cast<std::size_t>(w);
    }
    // fsync before the rename: after a crash the new name refers to the complete contents.
    if (::fsync(fd) != 0) {
        const int e = errno;
        ::close(fd);
        give_up("cannot write '" + path + "' (fsync)", e);
    }
    if (::close(fd) != 0) give_up("cannot write '" + path + "' (close)", errno);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) give_up("cannot write '" + path + "': cannot rename its temporary file '" + tmp + "' to it", errno);
}

}  // namespace dobshape::report
