#pragma once
/// \file ledger.hpp
/// \brief The reproduction ledger: one row per checkable statement of the paper.
///
/// A Claim holds the paper's value, ours, a tolerance with its reason, and the verdict
/// *expected* when the row was last reviewed. The verdict itself is never typed: it is
/// computed by verdict() from the values, the tolerance and the comparison. `make check`
/// fails when a computed verdict differs from the expected one, or when an invariant
/// (kind "invariant": an identity or bound that must hold whatever the paper says) fails.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dobshape::report {

/// How `reproduced` is compared with `paper`.
enum class Comparison {
    Within,   ///< |reproduced - paper| <= tolerance
    AtMost,   ///< reproduced <= paper + tolerance   (paper is an upper bound)
    AtLeast,  ///< reproduced >= paper - tolerance   (paper is a lower bound)
};

struct Claim {
    std::string id;         ///< fixed identifier, e.g. "eps_max"
    std::string source;     ///< where in the paper: "Sec. 3, Eq. (5)"
    std::string quantity;   ///< what is compared
    std::string unit;       ///< "" for dimensionless
    double paper = 0.0;     ///< the paper's value (or the bound, for AtMost/AtLeast)
    double reproduced = 0.0;
    double tolerance = 0.0;
    std::string tolerance_reason;  ///< why this tolerance (printed precision, eps x conditioning, ...)
    Comparison comparison = Comparison::Within;
    std::string kind = "paper";   ///< "paper" (a printed claim) or "invariant" (must hold)
    std::string expected_verdict; ///< "reproduced" or "not reproduced", as last reviewed
    std::string note;
};

/// "reproduced" or "not reproduced", computed from the values. NaN never reproduces.
std::string verdict(const Claim& c);
std::string to_string(Comparison c);
Comparison comparison_from_string(const std::string& s);

nlohmann::json to_json(const Claim& c);
Claim claim_from_json(const nlohmann::json& j);

/// A list of claims written by one generator. Written atomically (temporary file, then
/// rename), so a failed run never leaves a half-written file.
class ClaimSet {
public:
    void add(Claim c);
    const std::vector<Claim>& claims() const { return claims_; }
    /// Writes {"claims": [...]} to path. \throws std::runtime_error on I/O failure.
    void write(const std::string& path) const;

private:
    std::vector<Claim> claims_;
};

/// Writes text to path through a unique temporary file in the same folder (mkstemp: concurrent
/// writers of one path never collide), fsync and close checked, then rename(2): the path holds
/// the old contents or the complete new ones, never a mixture. On any failure the temporary
/// file is removed, so nothing is left behind.
/// \throws IoError (a std::runtime_error) naming the file when it cannot be written.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace dobshape::report
