// Tests of the ledger rows (src/report/ledger.hpp): verdicts in the words of each row kind,
// the validation of kinds and expected verdicts, and the JSON round trip.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "report/ledger.hpp"

using namespace dobshape;
using dobshape::report::Claim;
using dobshape::report::Comparison;

namespace {

Claim row(const std::string& kind, double paper, double ours, double tol, Comparison cmp, const std::string& expected) {
    Claim c;
    c.id = "row_" + kind;
    c.kind = kind;
    c.paper = paper;
    c.reproduced = ours;
    c.tolerance = tol;
    c.comparison = cmp;
    c.expected_verdict = expected;
    return c;
}

}  // namespace

TEST_CASE("the comparison decides, the kind names the verdict", "[ledger]") {
    // The same values give the same pass/fail in every kind; only the words differ.
    for (const auto& kind : report::kinds()) {
        const auto w = report::verdict_words(kind);
        CHECK(w.pass != w.fail);
        const Claim in = row(kind, 1.0, 1.04, 0.05, Comparison::Within, w.pass);
        const Claim out = row(kind, 1.0, 1.06, 0.05, Comparison::Within, w.pass);
        CHECK(report::passes(in));
        CHECK_FALSE(report::passes(out));
        CHECK(report::verdict(in) == w.pass);
        CHECK(report::verdict(out) == w.fail);
    }
    CHECK(report::verdict_words("paper").pass == "reproduced");
    CHECK(report::verdict_words("paper").fail == "not reproduced");
    CHECK(report::verdict_words("invariant").pass == "holds");
    CHECK(report::verdict_words("invariant").fail == "fails");
    CHECK(report::verdict_words("forensics").pass == "hypothesis fits");
    CHECK(report::verdict_words("forensics").fail == "does not fit (not adopted)");
    CHECK_THROWS_AS(report::verdict_words("claim"), InvalidArgument);
}

TEST_CASE("bounds and NaN", "[ledger]") {
    CHECK(report::passes(row("paper", 1.0, 0.9, 0.0, Comparison::AtMost, "reproduced")));
    CHECK_FALSE(report::passes(row("paper", 1.0, 10.03, 0.0, Comparison::AtMost, "reproduced")));
    CHECK(report::passes(row("paper", 0.626, 0.7, 5e-4, Comparison::AtLeast, "reproduced")));
    CHECK_FALSE(report::passes(row("paper", 0.626, 0.609, 5e-4, Comparison::AtLeast, "reproduced")));
    CHECK_FALSE(report::passes(row("paper", 1.0, std::nan(""), 1.0, Comparison::Within, "reproduced")));
    CHECK_FALSE(report::passes(row("paper", 1.0, 1.0, -1.0, Comparison::Within, "reproduced")));
}

TEST_CASE("only paper rows are reproduction claims; invariants, inputs, calibrations must pass", "[ledger]") {
    CHECK(report::counts_as_reproduction("paper"));
    for (const char* k : {"invariant", "forensics", "reconstructed", "input", "calibrated"})
        CHECK_FALSE(report::counts_as_reproduction(k));
    CHECK(report::must_pass("invariant"));
    CHECK(report::must_pass("input"));
    CHECK(report::must_pass("calibrated"));
    CHECK_FALSE(report::must_pass("paper"));
    CHECK_FALSE(report::must_pass("forensics"));
    // An invariant expected to fail, or a word of another kind, is refused.
    CHECK_THROWS_AS(report::validate(row("invariant", 0, 0, 0, Comparison::Within, "fails")), InvalidArgument);
    CHECK_THROWS_AS(report::validate(row("invariant", 0, 0, 0, Comparison::Within, "reproduced")), InvalidArgument);
    CHECK_THROWS_AS(report::validate(row("paper", 0, 0, 0, Comparison::Within, "holds")), InvalidArgument);
    CHECK_THROWS_AS(report::validate(row("guess", 0, 0, 0, Comparison::Within, "reproduced")), InvalidArgument);
    CHECK_NOTHROW(report::validate(row("forensics", 0, 1, 0, Comparison::Within, "does not fit (not adopted)")));
    report::ClaimSet set;
    set.add(row("paper", 0, 0, 0, Comparison::Within, "reproduced"));
    CHECK_THROWS_AS(set.add(row("paper", 0, 0, 0, Comparison::Within, "reproduced")), InvalidArgument);  // duplicate id
}

TEST_CASE("JSON round trip keeps kind, verdict and pass flag", "[ledger]") {
    const Claim c = row("forensics", 0.626, 0.609, 5e-4, Comparison::Within, "does not fit (not adopted)");
    const auto j = report::to_json(c);
    CHECK(j.at("kind") == "forensics");
    CHECK(j.at("verdict") == "does not fit (not adopted)");
    CHECK(j.at("passes") == false);
    const Claim back = report::claim_from_json(j);
    CHECK(back.kind == c.kind);
    CHECK(back.expected_verdict == c.expected_verdict);
    CHECK(report::verdict(back) == report::verdict(c));
    auto bad = j;
    bad["expected_verdict"] = "reproduced";  // a paper word on a forensics row
    CHECK_THROWS_AS(report::claim_from_json(bad), InvalidArgument);
}
