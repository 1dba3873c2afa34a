#include "io/spec.hpp"

#include <cmath>
#include <cstdio>
#include <complex>
#include <fstream>
#include <sstream>
#include <vector>

#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "verify/checks.hpp"

namespace dobshape::io {

namespace {

using json = nlohmann::json;
using cd = std::complex<double>;

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw InvalidArgument(path + ": " + what); }

std::string type_name(const json& j) { return j.type_name(); }

double number(const json& j, const std::string& path) {
    if (!j.is_number()) fail(path, std::string("expected a number, got ") + type_name(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "not a finite number");
    return v;
}

const json& object_field(const json& obj, const char* key, const std::string& path) {
    auto it = obj.find(key);
    if (it == obj.end()) fail(path, std::string("missing field \"") + key + "\"");
    return *it;
}

void only_fields(const json& obj, std::initializer_list<const char*> allowed, const std::string& path) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool ok = false;
        for (const char* a : allowed) ok = ok || it.key() == a;
        if (!ok) {
            std::string list;
            for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string("\"") + a + "\"";
            fail(path, "unknown field \"" + it.key() + "\" (allowed: " + list + ")");
        }
    }
}

std::vector<double> number_array(const json& j, const std::string& path, bool allow_empty) {
    if (!j.is_array()) fail(path, std::string("expected an array of numbers, got ") + type_name(j));
    if (!allow_empty && j.empty()) fail(path, "must not be empty");
    std::vector<double> v;
    v.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) v.push_back(number(j[i], path + "[" + std::to_string(i) + "]"));
    return v;
}

std::vector<cd> root_array(const json& j, const std::string& path) {
    if (!j.is_array()) fail(path, std::string("expected an array of roots, got ") + type_name(j));
    std::vector<cd> r;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (j[i].is_number()) {
            r.emplace_back(number(j[i], p), 0.0);
        } else if (j[i].is_array() && j[i].size() == 2) {
            r.emplace_back(number(j[i][0], p + "[0]"), number(j[i][1], p + "[1]"));
        } else {
            fail(p, "expected a number or [re, im]");
        }
    }
    return r;
}

/// A matrix given as an array of rows; `rows`/`cols` < 0 means "not yet known".
MatrixXd matrix(const json& j, const std::string& path) {
    if (!j.is_array()) fail(path, std::string("expected an array of rows, got ") + type_name(j));
    const Index r = static_cast<Index>(j.size());
    Index c = -1;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (!j[i].is_array()) fail(p, std::string("expected a row (array of numbers), got ") + type_name(j[i]));
        const Index ci = static_cast<Index>(j[i].size());
        if (c < 0) c = ci;
        else if (ci != c)
            fail(p, "row has " + std::to_string(ci) + " entries, row 0 has " + std::to_string(c));
    }
    if (c < 0) c = 0;
    MatrixXd M(r, c);
    for (Index i = 0; i < r; ++i)
        for (Index k = 0; k < c; ++k)
            M(i, k) = number(j[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)],
                             path + "[" + std::to_string(i) + "][" + std::to_string(k) + "]");
    return M;
}

/// Rewrites a library InvalidArgument from a constructor as a message naming the field.
template <class F>
auto named(const std::string& path, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const InvalidArgument& e) {
        fail(path, e.what());
    } catch (const NumericalFailure& e) {
        fail(path, std::string("cannot be realized: ") + e.what());
    }
}

/// Realization check of a tf/zpk (issue: a denominator expanded from (s + 1)^30 gave a
/// realization with DC gain 0.80 instead of 1). The realization must reproduce the given
/// polynomials / roots to 1e-6 relative wherever they can be evaluated accurately (the
/// allowance adds their own Horner rounding bound, verify::tf_realization_mismatch): a
/// well-conditioned tf is realized to ~1e-12, so 1e-6 refuses only a realization whose roots
/// are wrong in the leading digits.
constexpr double kRealizationRelTol = 1e-6;

void check_realization(const verify::Mismatch& m, const std::string& path, const std::string& why) {
    if (m.ratio <= 1.0) return;
    char b[200];
    std::snprintf(b, sizeof b, ": the realization differs from the given transfer function by %.3g at %.6g rad/s (peak |H| %.3g); ",
                  m.max_abs_error, m.at_rad_s, m.peak);
    throw NumericalFailure(path + b + why);
}

StateSpace parse_tf(const json& j, const std::string& path) {
    if (!j.is_object()) fail(path, std::string("expected an object {\"num\", \"den\"}, got ") + type_name(j));
    only_fields(j, {"num", "den"}, path);
    const Poly num = number_array(object_field(j, "num", path), path + ".num", false);
    const Poly den = number_array(object_field(j, "den", path), path + ".den", false);
    if (den.front() == 0.0) fail(path + ".den[0]", "leading coefficient must be nonzero");
    bool all_zero = true;
    for (double v : num) all_zero = all_zero && v == 0.0;
    if (all_zero) return StateSpace::gain(MatrixXd::Zero(1, 1));  // the zero transfer function
    std::size_t lead = 0;
    while (num[lead] == 0.0) ++lead;
    if (num.size() - lead > den.size())
        fail(path, "improper transfer function (degree of num " + std::to_string(num.size() - lead - 1) +
                       " > degree of den " + std::to_string(den.size() - 1) + ")");
    const TransferFunction tf = named(path, [&] { return TransferFunction(num, den); });
    const StateSpace ss = named(path, [&] { return to_ss(tf); });
    check_realization(verify::tf_realization_mismatch(tf, ss, kRealizationRelTol), path,
                      "the polynomials are too ill-conditioned to be realized from their roots (give the system as "
                      "zpk, whose roots are exact, or as ss)");
    return ss;
}

StateSpace parse_zpk(const json& j, const std::string& path) {
    if (!j.is_object()) fail(path, std::string("expected an object {\"z\", \"p\", \"k\"}, got ") + type_name(j));
    only_fields(j, {"z", "p", "k"}, path);
    std::vector<cd> z = j.contains("z") ? root_array(j["z"], path + ".z") : std::vector<cd>{};
    std::vector<cd> p = root_array(object_field(j, "p", path), path + ".p");
    const double k = number(object_field(j, "k", path), path + ".k");
    if (z.size() > p.size())
        fail(path, "improper: " + std::to_string(z.size()) + " zeros but only " + std::to_string(p.size()) + " poles");
    if (k == 0.0) return StateSpace::gain(MatrixXd::Zero(1, 1));
    const Zpk zk = named(path, [&] { return Zpk(z, p, k); });
    const StateSpace ss = named(path, [&] { return to_ss(zk); });
    check_realization(verify::zpk_realization_mismatch(zk, ss, kRealizationRelTol), path,
                      "its state-space realization does not reproduce the zeros/poles/gain (badly scaled roots?)");
    return ss;
}

StateSpace parse_ss(const json& j, const std::string& path) {
    if (!j.is_object()) fail(path, std::string("expected an object {\"A\", \"B\", \"C\", \"D\"}, got ") + type_name(j));
    only_fields(j, {"A", "B", "C", "D"}, path);
    MatrixXd A = matrix(object_field(j, "A", path), path + ".A");
    MatrixXd B = matrix(object_field(j, "B", path), path + ".B");
    MatrixXd C = matrix(object_field(j, "C", path), path + ".C");
    MatrixXd D = matrix(object_field(j, "D", path), path + ".D");
    if (D.rows() == 0 || D.cols() == 0) fail(path + ".D", "must have at least one row and one column");
    const Index n = A.rows();
    if (A.cols() != n) fail(path + ".A", "must be square, got " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
    if (n == 0) {  // a static gain: B and C carry no entries
        if (B.rows() != 0) fail(path + ".B", "must be [] when A is []");
        if (C.cols() != 0) fail(path + ".C", "must have no columns when A is []");
        return StateSpace::gain(D);
    }
    if (B.rows() != n) fail(path + ".B", "must have " + std::to_string(n) + " rows (as A), got " + std::to_string(B.rows()));
    if (C.cols() != n) fail(path + ".C", "must have " + std::to_string(n) + " columns (as A), got " + std::to_string(C.cols()));
    if (D.rows() != C.rows() || D.cols() != B.cols())
        fail(path + ".D", "must be " + std::to_string(C.rows()) + "x" + std::to_string(B.cols()) +
                              " (rows of C x columns of B), got " + std::to_string(D.rows()) + "x" + std::to_string(D.cols()));
    return named(path, [&] { return StateSpace(A, B, C, D); });
}

SystemSpec parse_siso_entry(const json& j, const std::string& path) {
    if (j.is_object() && (j.contains("num") || j.contains("den"))) return {parse_tf(j, path), "tf"};
    SystemSpec s = parse_system(j, path);
    if (s.ss.nu() != 1 || s.ss.ny() != 1)
        fail(path, "a tf_matrix entry must be SISO, got " + std::to_string(s.ss.ny()) + "x" + std::to_string(s.ss.nu()));
    return s;
}

StateSpace parse_tf_matrix(const json& j, const std::string& path) {
    if (!j.is_array() || j.empty()) fail(path, "expected a non-empty array of rows of SISO entries");
    std::size_t cols = 0;
    StateSpace G;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string pr = path + "[" + std::to_string(i) + "]";
        if (!j[i].is_array() || j[i].empty()) fail(pr, "expected a non-empty row of SISO entries");
        if (i == 0) cols = j[i].size();
        else if (j[i].size() != cols)
            fail(pr, "row has " + std::to_string(j[i].size()) + " entries, row 0 has " + std::to_string(cols));
        StateSpace row;
        for (std::size_t k = 0; k < cols; ++k) {
            const StateSpace e = parse_siso_entry(j[i][k], pr + "[" + std::to_string(k) + "]").ss;
            // hstack sums the outputs over stacked inputs: [G_i0 G_i1 ...]
            row = k == 0 ? e : hstack(row, e);
        }
        G = i == 0 ? row : vstack(G, row);
    }
    // Entries carry their own states; shared dynamics (a common denominator) appear once
    // after the staircase reduction.
    return named(path, [&] { return minreal(G).sys; });
}

void check_system_sane(const StateSpace& G, const std::string& path) {
    if (G.nu() == 0 || G.ny() == 0) fail(path, "empty system (no inputs or outputs)");
}

StateSpace diagonal_repeat(const StateSpace& W, Index n) {
    StateSpace R = W;
    for (Index i = 1; i < n; ++i) R = append(R, W);
    return R;
}

StateSpace weight(const json& j, const char* name, Index n, bool& given) {
    if (!j.contains(name)) {
        given = false;
        return StateSpace::gain(MatrixXd::Identity(n, n));
    }
    given = true;
    const std::string path = name;
    StateSpace W = parse_system(j[name], path).ss;
    if (W.nu() == 1 && W.ny() == 1 && n > 1) return diagonal_repeat(W, n);
    if (W.nu() != n || W.ny() != n)
        fail(path, "must be " + std::to_string(n) + "x" + std::to_string(n) + " (or SISO) to match the plant, got " +
                       std::to_string(W.ny()) + "x" + std::to_string(W.nu()));
    return W;
}

}  // namespace

SystemSpec parse_system(const json& j, const std::string& path) {
    if (!j.is_object())
        fail(path, std::string("expected a system object {\"tf\"|\"zpk\"|\"ss\"|\"tf_matrix\": ...}, got ") + type_name(j));
    if (j.size() != 1)
        fail(path, "expected exactly one of \"tf\", \"zpk\", \"ss\", \"tf_matrix\", got " + std::to_string(j.size()) + " fields");
    const std::string key = j.begin().key();
    const json& v = j.begin().value();
    const std::string p = path + "." + key;
    SystemSpec s;
    s.form = key;
    if (key == "tf") s.ss = parse_tf(v, p);
    else if (key == "zpk") s.ss = parse_zpk(v, p);
    else if (key == "ss") s.ss = parse_ss(v, p);
    else if (key == "tf_matrix") s.ss = parse_tf_matrix(v, p);
    else fail(path, "unknown system form \"" + key + "\" (expected \"tf\", \"zpk\", \"ss\" or \"tf_matrix\")");
    check_system_sane(s.ss, path);
    return s;
}

DesignSpec parse_spec(const json& j) {
    if (!j.is_object()) fail("spec", std::string("expected a JSON object, got ") + type_name(j));
    only_fields(j, {"plant", "W1", "W2", "gamma_factor", "sample_rate_hz", "name", "comment"}, "spec");
    if (j.contains("name") && !j["name"].is_string()) fail("name", "expected a string");
    if (j.contains("comment") && !j["comment"].is_string()) fail("comment", "expected a string");
    DesignSpec d;
    SystemSpec plant = parse_system(object_field(j, "plant", "spec"), "plant");
    d.plant = plant.ss;
    d.plant_form = plant.form;
    d.W1 = weight(j, "W1", d.plant.nu(), d.W1_given);
    d.W2 = weight(j, "W2", d.plant.ny(), d.W2_given);
    if (j.contains("gamma_factor")) {
        d.gamma_factor = number(j["gamma_factor"], "gamma_factor");
        if (!(d.gamma_factor >= 1.0)) fail("gamma_factor", "must be >= 1 (gamma = factor * gamma_min), got " + j["gamma_factor"].dump());
    }
    if (j.contains("sample_rate_hz")) {
        const double f = number(j["sample_rate_hz"], "sample_rate_hz");
        if (!(f > 0.0)) fail("sample_rate_hz", "must be > 0, got " + j["sample_rate_hz"].dump());
        d.sample_rate_hz = f;
    }
    return d;
}

DesignSpec parse_spec_text(std::string_view text) {
    json j;
    try {
        j = json::parse(text.begin(), text.end());
    } catch (const json::parse_error& e) {
        throw InvalidArgument(std::string("spec: malformed JSON: ") + e.what());
    } catch (const json::out_of_range& e) {  // e.g. 1e999: overflows a double
        throw InvalidArgument(std::string("spec: not a finite number in the JSON text: ") + e.what());
    } catch (const json::exception& e) {
        throw InvalidArgument(std::string("spec: malformed JSON: ") + e.what());
    }
    return parse_spec(j);
}

DesignSpec load_spec_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InvalidArgument(path + ": cannot open the spec file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InvalidArgument(path + ": cannot read the spec file");
    try {
        return parse_spec_text(ss.str());
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(path + ": " + e.what());
    }
}

json matrix_to_json(const MatrixXd& M) {
    json rows = json::array();
    for (Index i = 0; i < M.rows(); ++i) {
        json r = json::array();
        for (Index k = 0; k < M.cols(); ++k) r.push_back(M(i, k));
        rows.push_back(r);
    }
    return rows;
}

json ss_to_json(const StateSpace& G) {
    json j = {{"A", matrix_to_json(G.A)}, {"B", matrix_to_json(G.B)}, {"C", matrix_to_json(G.C)}, {"D", matrix_to_json(G.D)}};
    if (!G.is_continuous()) j["Ts"] = G.Ts;
    return j;
}

}  // namespace dobshape::io
