#pragma once
/// \file ledger.hpp
/// \brief The reproduction ledger: one row per checkable statement of the paper.
///
/// A Claim holds the paper's value, ours, a tolerance with its reason, and the verdict
/// *expected* when the row was last reviewed. The verdict itself is never typed: it is
/// computed by verdict() from the values, the tolerance and the comparison. `make check`
/// fails when a computed verdict differs from the expected one, or when an invariant
/// (kind "invariant": an identity or bound that must hold whatever the paper says) fails.
///
/// Every row has a kind, and each kind has its own two verdict words (verdict_words()):
///
/// | kind            | what the row is                                         | pass / fail words |
/// |-----------------|---------------------------------------------------------|-------------------|
/// | `paper`         | a result printed in the paper, computed from its data   | reproduced / not reproduced |
/// | `invariant`     | a property of our own computation that must hold        | holds / fails |
/// | `forensics`     | a tested explanation of a row that does not reproduce   | hypothesis fits / does not fit (not adopted) |
/// | `reconstructed` | an outcome of the reconstructed design (ours)           | met / not met |
/// | `input`         | a printed input restated (not a result)                 | input as printed / input differs |
/// | `calibrated`    | a value we calibrated an unknown input on (not a test)  | calibrated / calibration missed |
///
/// Only `paper` rows are reproduction claims (counts_as_reproduction()). Rows of kind
/// `invariant`, `input` and `calibrated` must pass: their expected verdict is the pass word.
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
    std::string kind = "paper";   ///< one of the kinds of verdict_words(): "paper", "invariant", "forensics", ...
    std::string expected_verdict; ///< one of the kind's two verdict words, as last reviewed
    std::string note;
};

/// The two verdict words of a row kind: `pass` when the comparison holds, `fail` otherwise.
struct VerdictWords {
    std::string pass;
    std::string fail;
};

/// The verdict words of `kind` (table in the file comment).
/// \throws InvalidArgument for an unknown kind.
VerdictWords verdict_words(const std::string& kind);
/// The known kinds, in the order of the table in the file comment.
const std::vector<std::string>& kinds();
/// True for the kinds that count as claims of the paper in the reproduction counts ("paper").
bool counts_as_reproduction(const std::string& kind);
/// True for the kinds whose rows must always pass ("invariant", "input", "calibrated").
bool must_pass(const std::string& kind);

/// Whether the comparison holds: |ours - paper| <= tolerance (Within), ours <= paper +
/// tolerance (AtMost), ours >= paper - tolerance (AtLeast). NaN never passes.
bool passes(const Claim& c);
/// The verdict computed from the values, in the words of the row's kind:
/// verdict_words(c.kind).pass if passes(c), else .fail.
std::string verdict(const Claim& c);
/// Checks kind and expected verdict (a word of the kind; the pass word for must_pass kinds).
/// \throws InvalidArgument naming the claim.
void validate(const Claim& c);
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
