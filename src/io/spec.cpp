#include "io/spec.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "core/io_error.hpp"
#include "io/spec_detail.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "verify/checks.hpp"

// The JSON tree is destroyed iteratively (no recursion on deep trees) from nlohmann-json 3.10 on
// (json_value::destroy flattens the tree onto a heap stack); older versions recurse.
static_assert(NLOHMANN_JSON_VERSION_MAJOR > 3 || (NLOHMANN_JSON_VERSION_MAJOR == 3 && NLOHMANN_JSON_VERSION_MINOR >= 10),
              "nlohmann-json >= 3.10 needed: its destructor does not recurse on deeply nested values");

namespace dobshape::io {

const std::vector<SpecField>& spec_fields() {
    // The parser's allowed fields (only_fields, parse_system_at) come from this table.
    static const std::vector<SpecField> fields = {
        {"spec", "plant", "<system>", "required", "the plant G, continuous or discrete (with \"Ts\"); at most 100 states and 32 inputs/outputs"},
        {"spec", "W1", "<system>", "identity (nu x nu)",
         "input weight (pre-compensator) of G_s = W2 G W1; minimum phase; a SISO weight on a MIMO plant is repeated on the diagonal; integral action: W1 = k (s + a)/s"},
        {"spec", "W2", "<system>", "identity (ny x ny)", "output weight (post-compensator); minimum phase; SISO repeated on the diagonal as W1"},
        {"spec", "gamma_factor", "number", "1.1", "gamma = gamma_factor * gamma_min (step 4 of the method); >= 1 (1: the optimal controller), <= 1000"},
        {"spec", "sample_rate_hz", "number", "none (a discrete spec: 1/Ts)",
         "rate of the digital implementation in Hz, within [0.001, 1e9]: needed by export, marks Nyquist in report; in a discrete spec it must equal 1/Ts"},
        {"spec", "name", "string", "none", "a label for the design; not used by it"},
        {"spec", "comment", "string", "none", "free text; not used by the design"},
        {"system", "tf", "object {num, den, Ts}", "one of tf, zpk, ss, tf_matrix", "SISO transfer function num(s)/den(s) (or in z with \"Ts\")"},
        {"system", "zpk", "object {z, p, k, Ts}", "one of tf, zpk, ss, tf_matrix", "SISO zeros, poles and gain: k prod(s - z_i) / prod(s - p_i)"},
        {"system", "ss", "object {A, B, C, D, Ts}", "one of tf, zpk, ss, tf_matrix", "state space dx/dt = A x + B u, y = C x + D u (x[k+1] = A x[k] + B u[k] with \"Ts\")"},
        {"system", "tf_matrix", "array of rows", "one of tf, zpk, ss, tf_matrix",
         "MIMO: rows (outputs) of SISO entries (inputs), each {\"num\", \"den\"} or any SISO <system>; realized minimally"},
        {"tf", "num", "array of numbers", "required", "numerator coefficients, highest power first; all zero: the zero system"},
        {"tf", "den", "array of numbers", "required", "denominator coefficients, highest power first; den[0] != 0, degree >= that of num (proper)"},
        {"tf", "Ts", "number", "none (continuous)",
         "sample time in seconds, within [1e-9, 1000]: a discrete system in z; all systems of a spec share one Ts (a static gain may omit it)"},
        {"zpk", "z", "array of roots", "[] (no zeros)", "zeros; a root is a number or [re, im]; at most as many as poles"},
        {"zpk", "p", "array of roots", "required", "poles; a root is a number or [re, im]"},
        {"zpk", "k", "number", "required", "gain k (0: the zero system)"},
        {"zpk", "Ts", "number", "none (continuous)", "sample time in seconds, as for tf"},
        {"ss", "A", "array of rows", "required", "n x n; [] for a static gain"},
        {"ss", "B", "array of rows", "required", "n x nu ([] when A is [])"},
        {"ss", "C", "array of rows", "required", "ny x n (rows [] when A is [])"},
        {"ss", "D", "array of rows", "required", "ny x nu, at least 1 x 1"},
        {"ss", "Ts", "number", "none (continuous)", "sample time in seconds, as for tf"},
    };
    return fields;
}

std::vector<std::string> spec_field_names(std::string_view object) {
    std::vector<std::string> names;
    for (const SpecField& f : spec_fields())
        if (object == f.object) names.emplace_back(f.name);
    return names;
}

namespace {

using json = nlohmann::json;
using cd = std::complex<double>;

using detail::coefficient;
using detail::fail;
using detail::key_quoted;
using detail::number;

std::string type_name(const json& j) { return j.type_name(); }

/// A key as a field-path component: bare when it is a plain name, quoted otherwise.
std::string path_key(const std::string& key) {
    bool plain = !key.empty() && key.size() <= 40;
    for (char c : key) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    return plain ? key : "[" + key_quoted(key) + "]";
}

std::string field(const std::string& parent, const std::string& key) {
    return parent == "spec" ? path_key(key) : parent + "." + path_key(key);
}

std::string count_limit(std::size_t n, std::size_t max, const char* what) {
    return "has " + std::to_string(n) + " " + what + ", at most " + std::to_string(max);
}

const json& object_field(const json& obj, const char* key, const std::string& path) {
    auto it = obj.find(key);
    if (it == obj.end()) fail(path, std::string("missing field \"") + key + "\"");
    return *it;
}

/// Refuses a field of \p obj that spec_fields() does not list for \p object.
void only_fields(const json& obj, std::string_view object, const std::string& path) {
    detail::only_fields(obj, spec_fields(), object, path);
}

std::vector<double> number_array(const json& j, const std::string& path, bool allow_empty) {
    if (!j.is_array()) fail(path, std::string("expected an array of numbers, got ") + type_name(j));
    if (!allow_empty && j.empty()) fail(path, "must not be empty");
    // a polynomial of degree kMaxStates is the longest whose realization fits the state limit
    if (j.size() > limits::kMaxStates + 1)
        fail(path, count_limit(j.size(), limits::kMaxStates + 1, "coefficients") + " (degree " +
                       std::to_string(limits::kMaxStates) + ", the state limit)");
    std::vector<double> v;
    v.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) v.push_back(coefficient(j[i], path + "[" + std::to_string(i) + "]"));
    return v;
}

std::vector<cd> root_array(const json& j, const std::string& path) {
    if (!j.is_array()) fail(path, std::string("expected an array of roots, got ") + type_name(j));
    if (j.size() > limits::kMaxStates) fail(path, count_limit(j.size(), limits::kMaxStates, "roots") + " (the state limit)");
    std::vector<cd> r;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (j[i].is_number()) {
            r.emplace_back(coefficient(j[i], p), 0.0);
        } else if (j[i].is_array() && j[i].size() == 2) {
            r.emplace_back(coefficient(j[i][0], p + "[0]"), coefficient(j[i][1], p + "[1]"));
        } else {
            fail(p, "expected a number or [re, im]");
        }
    }
    return r;
}

/// A matrix given as an array of rows, at most max_rows x max_cols (checked before anything
/// is allocated).
MatrixXd matrix(const json& j, const std::string& path, std::size_t max_rows, std::size_t max_cols) {
    if (!j.is_array()) fail(path, std::string("expected an array of rows, got ") + type_name(j));
    if (j.size() > max_rows) fail(path, count_limit(j.size(), max_rows, "rows"));
    const Index r = static_cast<Index>(j.size());
    Index c = -1;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (!j[i].is_array()) fail(p, std::string("expected a row (array of numbers), got ") + type_name(j[i]));
        if (j[i].size() > max_cols) fail(p, count_limit(j[i].size(), max_cols, "entries"));
        const Index ci = static_cast<Index>(j[i].size());
        if (c < 0) c = ci;
        else if (ci != c)
            fail(p, "row has " + std::to_string(ci) + " entries, row 0 has " + std::to_string(c));
    }
    if (c < 0) c = 0;
    MatrixXd M(r, c);
    for (Index i = 0; i < r; ++i)
        for (Index k = 0; k < c; ++k)
            M(i, k) = coefficient(j[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)],
                                  path + "[" + std::to_string(i) + "][" + std::to_string(k) + "]");
    return M;
}

/// Rewrites a library InvalidArgument from a constructor as a message naming the field.
template <class F>
auto named(const std::string& path, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const InvalidArgument& e) {
        // NaN/Inf can only come from overflow here: every coefficient was checked finite
        if (std::string(e.what()).find("NaN or Inf") != std::string::npos)
            fail(path, std::string("the realization overflows: the coefficients are too far apart in magnitude (") +
                           e.what() + ")");
        fail(path, e.what());
    } catch (const NumericalFailure& e) {
        fail(path, std::string("cannot be realized: ") + e.what());
    }
}

/// Realization check of a tf/zpk (the failure it catches: a denominator expanded from (s + 1)^30 gave a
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

/// "Ts": a sample time in seconds, finite, within [kMinSampleTimeS, kMaxSampleTimeS].
double sample_time(const json& j, const std::string& path) {
    const double t = number(j, path);
    if (!(t > 0.0)) fail(path, "must be > 0 (the sample time in seconds of a discrete system), got " + j.dump());
    if (!(t >= limits::kMinSampleTimeS && t <= limits::kMaxSampleTimeS))
        fail(path, "must be within [1e-9, 1000] s (the range of sample_rate_hz, as a sample time), got " + j.dump());
    return t;
}

/// The system of a tf/zpk/ss object \p v at \p path, made discrete when \p v has "Ts". The
/// realization (and its check against the given polynomials or roots) is algebraic, the same
/// for the variable s or z; the sample time is attached afterwards.
SystemSpec with_sample_time(const json& v, const std::string& path, const StateSpace& ss, std::string form) {
    SystemSpec out;
    out.form = std::move(form);
    out.ss = ss;
    if (v.is_object() && v.contains("Ts")) {
        out.ts_path = path + ".Ts";
        const double t = sample_time(v["Ts"], out.ts_path);
        out.ss = StateSpace(ss.A, ss.B, ss.C, ss.D, t);
    }
    return out;
}

/// One sample time for all of \p systems (each with the field path that names it): every
/// "Ts" given must be equal; a system with states and without "Ts" is a mismatch when another
/// has one; a static gain without "Ts" takes it. Returns the index of the system whose "Ts" set
/// the sample time, or -1 when none has one (all continuous).
int unify_sample_time(const std::vector<std::pair<SystemSpec*, std::string>>& systems) {
    int ref = -1;
    for (std::size_t i = 0; i < systems.size() && ref < 0; ++i)
        if (!systems[i].first->ts_path.empty()) ref = static_cast<int>(i);
    if (ref < 0) return -1;
    const SystemSpec& r = *systems[static_cast<std::size_t>(ref)].first;
    const double Ts = r.ss.Ts;
    const std::string ref_text = r.ts_path + " = " + json(Ts).dump() + " s";
    for (const auto& [sys, name] : systems) {
        if (!sys->ts_path.empty()) {
            if (sys->ss.Ts != Ts)
                fail(sys->ts_path, json(sys->ss.Ts).dump() + " s differs from " + ref_text +
                                       " (all systems of a spec share one sample time)");
        } else if (sys->ss.nx() > 0) {
            fail(name, "continuous-time (no \"Ts\") but " + ref_text +
                           ": all systems of a spec share one sample time; give it \"Ts\" too (only a static gain "
                           "may omit it)");
        } else {
            sys->ss = StateSpace::gain(sys->ss.D, Ts);  // a static gain is the same gain at every rate
        }
    }
    return ref;
}

StateSpace parse_tf(const json& j, const std::string& path) {
    if (!j.is_object()) fail(path, std::string("expected an object {\"num\", \"den\"}, got ") + type_name(j));
    only_fields(j, "tf", path);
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
    only_fields(j, "zpk", path);
    std::vector<cd> z = j.contains("z") ? root_array(j["z"], path + ".z") : std::vector<cd>{};
    std::vector<cd> p = root_array(object_field(j, "p", path), path + ".p");
    const double k = coefficient(object_field(j, "k", path), path + ".k");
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
    only_fields(j, "ss", path);
    using limits::kMaxChannels, limits::kMaxStates;
    MatrixXd A = matrix(object_field(j, "A", path), path + ".A", kMaxStates, kMaxStates);
    MatrixXd B = matrix(object_field(j, "B", path), path + ".B", kMaxStates, kMaxChannels);
    MatrixXd C = matrix(object_field(j, "C", path), path + ".C", kMaxChannels, kMaxStates);
    MatrixXd D = matrix(object_field(j, "D", path), path + ".D", kMaxChannels, kMaxChannels);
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

SystemSpec parse_system_at(const json& j, const std::string& path, int nesting);

SystemSpec parse_siso_entry(const json& j, const std::string& path, int nesting) {
    if (j.is_object() && (j.contains("num") || j.contains("den"))) return with_sample_time(j, path, parse_tf(j, path), "tf");
    SystemSpec s = parse_system_at(j, path, nesting);
    if (s.ss.nu() != 1 || s.ss.ny() != 1)
        fail(path, "a tf_matrix entry must be SISO, got " + std::to_string(s.ss.ny()) + "x" + std::to_string(s.ss.nu()));
    return s;
}

SystemSpec parse_tf_matrix(const json& j, const std::string& path, int nesting) {
    using limits::kMaxChannels, limits::kMaxStates;
    if (!j.is_array() || j.empty()) fail(path, "expected a non-empty array of rows of SISO entries");
    if (j.size() > kMaxChannels) fail(path, count_limit(j.size(), kMaxChannels, "rows (outputs)"));
    std::size_t cols = 0;
    // every entry carries its own states until minreal(): their sum is bounded before any of
    // the (dense, quadratic in the order) stacking is done
    std::size_t states = 0;
    std::vector<std::vector<SystemSpec>> entries(j.size());
    std::vector<std::pair<SystemSpec*, std::string>> all;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string pr = path + "[" + std::to_string(i) + "]";
        if (!j[i].is_array() || j[i].empty()) fail(pr, "expected a non-empty row of SISO entries");
        if (j[i].size() > kMaxChannels) fail(pr, count_limit(j[i].size(), kMaxChannels, "entries (inputs)"));
        if (i == 0) cols = j[i].size();
        else if (j[i].size() != cols)
            fail(pr, "row has " + std::to_string(j[i].size()) + " entries, row 0 has " + std::to_string(cols));
        for (std::size_t k = 0; k < cols; ++k) {
            const std::string pe = pr + "[" + std::to_string(k) + "]";
            entries[i].push_back(parse_siso_entry(j[i][k], pe, nesting + 1));
            states += static_cast<std::size_t>(entries[i].back().ss.nx());
            if (states > kMaxStates)
                fail(pe, "the entries up to here have " + std::to_string(states) + " states in all, at most " +
                             std::to_string(kMaxStates) + " (the state limit, before the minimal realization)");
        }
    }
    for (std::size_t i = 0; i < entries.size(); ++i)
        for (std::size_t k = 0; k < cols; ++k)
            all.emplace_back(&entries[i][k], path + "[" + std::to_string(i) + "][" + std::to_string(k) + "]");
    const int ref = unify_sample_time(all);  // the entries share one sample time (or none)
    StateSpace G;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        StateSpace row;
        // hstack sums the outputs over stacked inputs: [G_i0 G_i1 ...]
        for (std::size_t k = 0; k < cols; ++k) row = k == 0 ? entries[i][k].ss : hstack(row, entries[i][k].ss);
        G = i == 0 ? row : vstack(G, row);
    }
    SystemSpec out;
    out.form = "tf_matrix";
    if (ref >= 0) out.ts_path = all[static_cast<std::size_t>(ref)].first->ts_path;
    // Entries carry their own states; shared dynamics (a common denominator) appear once
    // after the staircase reduction.
    out.ss = named(path, [&] { return minreal(G).sys; });
    return out;
}

void check_system_sane(const StateSpace& G, const std::string& path) {
    if (G.nu() == 0 || G.ny() == 0) fail(path, "empty system (no inputs or outputs)");
    if (static_cast<std::size_t>(G.nx()) > limits::kMaxStates)
        fail(path, count_limit(static_cast<std::size_t>(G.nx()), limits::kMaxStates, "states"));
    if (static_cast<std::size_t>(G.nu()) > limits::kMaxChannels)
        fail(path, count_limit(static_cast<std::size_t>(G.nu()), limits::kMaxChannels, "inputs"));
    if (static_cast<std::size_t>(G.ny()) > limits::kMaxChannels)
        fail(path, count_limit(static_cast<std::size_t>(G.ny()), limits::kMaxChannels, "outputs"));
}

StateSpace diagonal_repeat(const StateSpace& W, Index n) {
    StateSpace R = W;
    for (Index i = 1; i < n; ++i) R = append(R, W);
    return R;
}

SystemSpec weight(const json& j, const char* name, Index n, bool& given) {
    SystemSpec out;
    if (!j.contains(name)) {
        given = false;
        out.form = "ss";
        out.ss = StateSpace::gain(MatrixXd::Identity(n, n));  // takes the spec's sample time (a static gain)
        return out;
    }
    given = true;
    const std::string path = name;
    out = parse_system(j[name], path);
    const StateSpace& W = out.ss;
    if (W.nu() == 1 && W.ny() == 1 && n > 1) {
        const std::size_t states = static_cast<std::size_t>(W.nx()) * static_cast<std::size_t>(n);
        if (states > limits::kMaxStates)
            fail(path, "repeated on the " + std::to_string(n) + " channels it " + count_limit(states, limits::kMaxStates, "states"));
        out.ss = diagonal_repeat(W, n);
        return out;
    }
    if (W.nu() != n || W.ny() != n)
        fail(path, "must be " + std::to_string(n) + "x" + std::to_string(n) + " (or SISO) to match the plant, got " +
                       std::to_string(W.ny()) + "x" + std::to_string(W.nu()));
    return out;
}

}  // namespace

namespace {

SystemSpec parse_system_at(const json& j, const std::string& path, int nesting) {
    // tf_matrix entries are systems themselves; the bound keeps the recursion (and the
    // realizations it stacks) shallow whatever the input, JSON document or text
    if (nesting > limits::kMaxSystemNesting)
        fail(path, "systems nested deeper than " + std::to_string(limits::kMaxSystemNesting) +
                       " levels (a tf_matrix entry that is a tf_matrix ...)");
    if (!j.is_object())
        fail(path, std::string("expected a system object {\"tf\"|\"zpk\"|\"ss\"|\"tf_matrix\": ...}, got ") + type_name(j));
    if (j.size() != 1)
        fail(path, "expected exactly one of \"tf\", \"zpk\", \"ss\", \"tf_matrix\", got " + std::to_string(j.size()) + " fields");
    const std::string key = j.begin().key();
    const std::vector<std::string> forms = spec_field_names("system");  // the documented forms
    if (std::find(forms.begin(), forms.end(), key) == forms.end())
        fail(path, "unknown system form " + key_quoted(key) + " (expected \"tf\", \"zpk\", \"ss\" or \"tf_matrix\")");
    const json& v = j.begin().value();
    const std::string p = path + "." + path_key(key);
    SystemSpec s;
    if (key == "tf") s = with_sample_time(v, p, parse_tf(v, p), key);
    else if (key == "zpk") s = with_sample_time(v, p, parse_zpk(v, p), key);
    else if (key == "ss") s = with_sample_time(v, p, parse_ss(v, p), key);
    else if (key == "tf_matrix") s = parse_tf_matrix(v, p, nesting);
    else fail(path, "unknown system form " + key_quoted(key) + " (expected \"tf\", \"zpk\", \"ss\" or \"tf_matrix\")");
    check_system_sane(s.ss, path);
    return s;
}

}  // namespace

SystemSpec parse_system(const json& j, const std::string& path) { return parse_system_at(j, path, 1); }

DesignSpec parse_spec(const json& j) {
    if (!j.is_object()) fail("spec", std::string("expected a JSON object, got ") + type_name(j));
    only_fields(j, "spec", "spec");
    if (j.contains("name") && !j["name"].is_string()) fail("name", "expected a string");
    if (j.contains("comment") && !j["comment"].is_string()) fail("comment", "expected a string");
    DesignSpec d;
    SystemSpec plant = parse_system(object_field(j, "plant", "spec"), "plant");
    d.plant = plant.ss;
    d.plant_form = plant.form;
    SystemSpec w1 = weight(j, "W1", d.plant.nu(), d.W1_given);
    SystemSpec w2 = weight(j, "W2", d.plant.ny(), d.W2_given);
    // one sample time for the spec (or none): see spec.hpp
    const int ref = unify_sample_time({{&plant, "plant"}, {&w1, "W1"}, {&w2, "W2"}});
    d.plant = plant.ss;
    d.W1 = w1.ss;
    d.W2 = w2.ss;
    if (ref >= 0) {
        d.Ts = d.plant.Ts;
        d.ts_path = (ref == 0 ? plant : ref == 1 ? w1 : w2).ts_path;
    }
    const std::size_t shaped = static_cast<std::size_t>(d.plant.nx() + d.W1.nx() + d.W2.nx());
    if (shaped == 0)
        fail("plant", "a static gain (no states) with static weights: the shaped plant W2 G W1 has no dynamics to design "
                      "for (give the plant or a weight dynamics)");
    if (shaped > limits::kMaxStates)
        fail("spec", "plant, W1 and W2 have " + std::to_string(shaped) + " states in all (the shaped plant W2 G W1), at most " +
                         std::to_string(limits::kMaxStates));
    if (j.contains("gamma_factor")) {
        d.gamma_factor = number(j["gamma_factor"], "gamma_factor");
        if (!(d.gamma_factor >= 1.0)) fail("gamma_factor", "must be >= 1 (gamma = factor * gamma_min), got " + j["gamma_factor"].dump());
        if (!(d.gamma_factor <= limits::kMaxGammaFactor))
            fail("gamma_factor", "must be <= 1000 (gamma = factor * gamma_min; beyond, the design is its gamma -> infinity "
                                 "limit), got " + j["gamma_factor"].dump());
    }
    if (j.contains("sample_rate_hz")) {
        const double f = number(j["sample_rate_hz"], "sample_rate_hz");
        if (!(f > 0.0)) fail("sample_rate_hz", "must be > 0, got " + j["sample_rate_hz"].dump());
        if (!(f >= limits::kMinSampleRateHz && f <= limits::kMaxSampleRateHz))
            fail("sample_rate_hz", "must be within [0.001, 1e9] Hz (1 mHz to 1 GHz, the range the discretization and its "
                                   "frequency grids are made for), got " + j["sample_rate_hz"].dump());
        // a discrete spec: the rate is 1/Ts; 1e-12 relative, as two decimal spellings of the same
        // rate (40000 and 1/2.5e-05) round differently in the last bits
        if (d.is_discrete() && !(std::abs(f * d.Ts - 1.0) <= 1e-12))
            fail("sample_rate_hz", j["sample_rate_hz"].dump() + " Hz is not 1/Ts of the discrete spec (" + d.ts_path + " = " +
                                       json(d.Ts).dump() + " s, so 1/Ts = " + json(1.0 / d.Ts).dump() +
                                       " Hz); give the same rate or omit sample_rate_hz");
        d.sample_rate_hz = f;
    }
    if (d.is_discrete() && !d.sample_rate_hz) d.sample_rate_hz = 1.0 / d.Ts;
    return d;
}

namespace {

/// Builds the JSON tree from nlohmann's SAX events, refusing during the parse, before any big
/// structure exists: nesting deeper than kMaxJsonDepth (the tree stays shallow, so nothing
/// that walks it recursively can overflow the stack) and a key repeated in an object (JSON
/// parsers disagree on which copy wins; json::parse keeps the last one silently).
/// The tree is built as nlohmann's own DOM parser does: a stack of the open containers, each
/// pointing into its parent, which grows no further while the child is open.
class SpecBuilder {
public:
    explicit SpecBuilder(json& root) : root_(root) {}

    bool null() { return add(json(nullptr)); }
    bool boolean(bool b) { return add(json(b)); }
    bool number_integer(json::number_integer_t v) { return add(json(v)); }
    bool number_unsigned(json::number_unsigned_t v) { return add(json(v)); }
    bool number_float(json::number_float_t v, const json::string_t&) { return add(json(v)); }
    bool string(json::string_t& v) { return add(json(std::move(v))); }
    bool binary(json::binary_t& v) { return add(json::binary(std::move(v))); }  // not produced by JSON text
    bool start_object(std::size_t) { return open(json::object()); }
    bool start_array(std::size_t) { return open(json::array()); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }
    bool key(json::string_t& k) {
        Level& top = stack_.back();
        if (top.node->contains(k)) return refuse(top.path + ": duplicate key " + key_quoted(k) + " (each key may appear once)");
        key_ = std::move(k);
        return true;
    }
    bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) {
        // 406: a number that overflows a double (1e999); json gives no other way to write Inf
        const std::string what = e.id == 406 ? "not a finite number in the JSON text" : "malformed JSON";
        return refuse("spec: " + what + " at byte " + std::to_string(position) + ": " + e.what());
    }

    const std::string& error() const { return error_; }

private:
    struct Level {
        json* node;
        std::string path;
    };

    std::string child_path() const {
        if (stack_.empty()) return "spec";
        const Level& top = stack_.back();
        if (top.node->is_object()) return field(top.path, key_);
        return top.path + "[" + std::to_string(top.node->size()) + "]";
    }
    json* insert(json&& v) {
        if (stack_.empty()) {
            root_ = std::move(v);
            return &root_;
        }
        json& top = *stack_.back().node;
        if (top.is_object()) {
            json& slot = top[key_];
            slot = std::move(v);
            return &slot;
        }
        top.push_back(std::move(v));
        return &top.back();
    }
    bool add(json&& v) {
        insert(std::move(v));
        return true;
    }
    bool open(json&& container) {
        std::string p = child_path();
        if (stack_.size() >= limits::kMaxJsonDepth)
            return refuse(p + ": JSON arrays/objects nested deeper than " + std::to_string(limits::kMaxJsonDepth) + " levels");
        json* n = insert(std::move(container));
        stack_.push_back({n, std::move(p)});
        return true;
    }
    bool close() {
        stack_.pop_back();
        return true;
    }
    bool refuse(std::string what) {
        if (error_.empty()) error_ = std::move(what);
        return false;
    }

    json& root_;
    std::vector<Level> stack_;
    std::string key_;
    std::string error_;
};

/// Length of the valid UTF-8 sequence at text[i] (RFC 3629: no overlong forms, no surrogates,
/// at most U+10FFFF), 0 when invalid.
std::size_t utf8_length(std::string_view t, std::size_t i) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(t[k]); };
    const unsigned char c = b(i);
    if (c < 0x80) return 1;
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) n = 2;
    else if (c == 0xE0) n = 3, lo = 0xA0;
    else if (c >= 0xE1 && c <= 0xEC) n = 3;
    else if (c == 0xED) n = 3, hi = 0x9F;
    else if (c >= 0xEE && c <= 0xEF) n = 3;
    else if (c == 0xF0) n = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) n = 4;
    else if (c == 0xF4) n = 4, hi = 0x8F;
    else return 0;
    if (i + n > t.size()) return 0;
    if (b(i + 1) < lo || b(i + 1) > hi) return 0;
    for (std::size_t k = 2; k < n; ++k)
        if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
    return n;
}

}  // namespace

json parse_spec_json(std::string_view text) {
    // A NUL ends the text for C-string readers and is never valid JSON; bytes after it would
    // otherwise be silently ignored by some readers. Refuse it wherever it is.
    const std::size_t nul = text.find('\0');
    if (nul != std::string_view::npos)
        throw InvalidArgument("spec: NUL byte at byte " + std::to_string(nul) + " (a JSON text has none; binary file?)");
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t n = utf8_length(text, i);
        if (n == 0) throw InvalidArgument("spec: invalid UTF-8 at byte " + std::to_string(i) + " (JSON text is UTF-8)");
        i += n;
    }
    if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
        throw InvalidArgument("spec: malformed JSON: the text is empty (expected a JSON object)");
    json j;
    SpecBuilder b(j);
    const bool ok = json::sax_parse(text.begin(), text.end(), &b);
    if (!ok || !b.error().empty()) throw InvalidArgument(b.error().empty() ? "spec: malformed JSON" : b.error());
    return j;
}

DesignSpec parse_spec_text(std::string_view text) { return parse_spec(parse_spec_json(text)); }

DesignSpec load_spec_file(const std::string& path) {
    const std::string text = detail::read_spec_file(path);
    try {
        return parse_spec_text(text);
    } catch (const InvalidArgument& ex) {
        throw InvalidArgument(path + ": " + ex.what());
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
