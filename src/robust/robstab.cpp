#include "robust/robstab.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"

namespace dobshape {

using cd = std::complex<double>;

// ---------------------------------------------------------------------------------------
// Expressions
// ---------------------------------------------------------------------------------------

struct ParamExpression::Node {
    enum class Op { Num, Param, Add, Sub, Mul, Div, Neg, Pow } op = Op::Num;
    double value = 0.0;  // Num
    int index = -1;      // Param
    int exponent = 0;    // Pow
    bool constant = true;
    std::shared_ptr<const Node> a, b;
};

namespace {

using Node = ParamExpression::Node;
using NodeP = std::shared_ptr<const Node>;

/// Limits of an expression, each with its reason: the text (a physical coefficient needs a few
/// dozen characters), the nesting of parentheses (recursion depth of the parser), the power
/// (a polynomial of degree 16 in one parameter is far beyond any physical model, and keeps
/// the number of LFT channels bounded).
constexpr std::size_t kMaxExprChars = 2000;
constexpr int kMaxDepth = 64;
constexpr int kMaxPower = 16;
/// Terms of one expanded polynomial and LFT chain channels of a whole plant: the μ problem is
/// dense in Σ r_i, and the chains are only the starting point of the reduction.
constexpr std::size_t kMaxTerms = 4096;
constexpr Index kMaxChannels = 400;

class Parser {
public:
    Parser(const std::string& t, const std::vector<UncertainParameter>& p) : s_(t), params_(p) {}
    NodeP parse() {
        NodeP n = expr(0);
        skip();
        if (i_ != s_.size()) fail("unexpected '" + std::string(1, s_[i_]) + "'");
        return n;
    }

private:
    const std::string& s_;
    const std::vector<UncertainParameter>& params_;
    std::size_t i_ = 0;

    [[noreturn]] void fail(const std::string& what) const {
        throw InvalidArgument("expression \"" + s_ + "\": " + what + " at character " + std::to_string(i_ + 1));
    }
    void skip() {
        while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    static NodeP make(Node::Op op, NodeP a, NodeP b) {
        auto n = std::make_shared<Node>();
        n->op = op;
        n->constant = a->constant && (!b || b->constant);
        n->a = std::move(a);
        n->b = std::move(b);
        return n;
    }
    NodeP expr(int depth) {
        if (depth > kMaxDepth) fail("nested deeper than " + std::to_string(kMaxDepth) + " levels");
        NodeP n = term(depth);
        for (;;) {
            skip();
            if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) {
                const Node::Op op = s_[i_] == '+' ? Node::Op::Add : Node::Op::Sub;
                ++i_;
                n = make(op, n, term(depth));
            } else {
                return n;
            }
        }
    }
    NodeP term(int depth) {
        NodeP n = unary(depth);
        for (;;) {
            skip();
            if (i_ < s_.size() && (s_[i_] == '*' || s_[i_] == '/')) {
                const bool div = s_[i_] == '/';
                const std::size_t at = i_;
                ++i_;
                NodeP r = unary(depth);
                if (div) {
                    if (!r->constant) {
                        i_ = at;
                        fail("division by an expression of a parameter (rational dependence) is not supported; "
                             "introduce the reciprocal as a parameter of its own");
                    }
                }
                n = make(div ? Node::Op::Div : Node::Op::Mul, n, r);
            } else {
                return n;
            }
        }
    }
    NodeP unary(int depth) {
        skip();
        if (i_ < s_.size() && (s_[i_] == '-' || s_[i_] == '+')) {
            const bool neg = s_[i_] == '-';
            ++i_;
            NodeP a = unary(depth + 1);
            return neg ? make(Node::Op::Neg, a, nullptr) : a;
        }
        return power(depth);
    }
    NodeP power(int depth) {
        NodeP n = primary(depth);
        skip();
        if (i_ < s_.size() && s_[i_] == '^') {
            ++i_;
            skip();
            std::size_t j = i_;
            while (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) ++j;
            if (j == i_) fail("expected a non-negative integer power after '^'");
            if (j - i_ > 3 || std::stoi(s_.substr(i_, j - i_)) > kMaxPower)
                fail("power above " + std::to_string(kMaxPower));
            const int e = std::stoi(s_.substr(i_, j - i_));
            i_ = j;
            auto p = std::make_shared<Node>();
            p->op = Node::Op::Pow;
            p->exponent = e;
            p->constant = n->constant;
            p->a = n;
            return p;
        }
        return n;
    }
    NodeP primary(int depth) {
        skip();
        if (i_ >= s_.size()) fail("unexpected end");
        const char c = s_[i_];
        if (c == '(') {
            ++i_;
            NodeP n = expr(depth + 1);
            skip();
            if (i_ >= s_.size() || s_[i_] != ')') fail("expected ')'");
            ++i_;
            return n;
        }
        if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
            const char* begin = s_.c_str() + i_;
            char* end = nullptr;
            const double v = std::strtod(begin, &end);
            if (end == begin || !std::isfinite(v)) fail("bad number");
            i_ += static_cast<std::size_t>(end - begin);
            auto n = std::make_shared<Node>();
            n->value = v;
            return n;
        }
        if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
            std::size_t j = i_;
            while (j < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[j])) || s_[j] == '_')) ++j;
            const std::string name = s_.substr(i_, j - i_);
            for (std::size_t k = 0; k < params_.size(); ++k)
                if (params_[k].name == name) {
                    i_ = j;
                    auto n = std::make_shared<Node>();
                    n->op = Node::Op::Param;
                    n->index = static_cast<int>(k);
                    n->constant = false;
                    return n;
                }
            std::string list;
            for (const auto& p : params_) list += (list.empty() ? "" : ", ") + p.name;
            fail("unknown name '" + name + "' (parameters: " + (list.empty() ? "none" : list) + ")");
        }
        fail("unexpected '" + std::string(1, c) + "'");
    }
};

double eval_node(const Node& n, const VectorXd& p) {
    switch (n.op) {
        case Node::Op::Num: return n.value;
        case Node::Op::Param: return p(n.index);
        case Node::Op::Add: return eval_node(*n.a, p) + eval_node(*n.b, p);
        case Node::Op::Sub: return eval_node(*n.a, p) - eval_node(*n.b, p);
        case Node::Op::Mul: return eval_node(*n.a, p) * eval_node(*n.b, p);
        case Node::Op::Div: return eval_node(*n.a, p) / eval_node(*n.b, p);
        case Node::Op::Neg: return -eval_node(*n.a, p);
        case Node::Op::Pow: {
            const double b = eval_node(*n.a, p);
            double r = 1.0;
            for (int k = 0; k < n.exponent; ++k) r *= b;
            return r;
        }
    }
    return 0.0;
}

/// A polynomial in the normalized δ: exponent vector → coefficient.
using DeltaPoly = std::map<std::vector<int>, double>;

DeltaPoly poly_const(double v, std::size_t n) {
    DeltaPoly p;
    if (v != 0.0) p[std::vector<int>(n, 0)] = v;
    return p;
}
DeltaPoly poly_add(const DeltaPoly& a, const DeltaPoly& b, double sb) {
    DeltaPoly r = a;
    for (const auto& [e, c] : b) r[e] += sb * c;
    return r;
}
DeltaPoly poly_scale(const DeltaPoly& a, double s) {
    DeltaPoly r;
    if (s == 0.0) return r;
    for (const auto& [e, c] : a) r[e] = s * c;
    return r;
}
DeltaPoly poly_mul(const DeltaPoly& a, const DeltaPoly& b, const std::string& text) {
    if (a.size() * b.size() > kMaxTerms * 16)
        throw InvalidArgument("expression \"" + text + "\": expands to more than " + std::to_string(kMaxTerms) + " terms");
    DeltaPoly r;
    for (const auto& [ea, ca] : a)
        for (const auto& [eb, cb] : b) {
            std::vector<int> e = ea;
            for (std::size_t k = 0; k < e.size(); ++k) e[k] += eb[k];
            r[e] += ca * cb;
        }
    if (r.size() > kMaxTerms)
        throw InvalidArgument("expression \"" + text + "\": expands to more than " + std::to_string(kMaxTerms) + " terms");
    return r;
}

DeltaPoly to_poly(const Node& n, const std::vector<UncertainParameter>& params, const std::string& text) {
    const std::size_t np = params.size();
    switch (n.op) {
        case Node::Op::Num: return poly_const(n.value, np);
        case Node::Op::Param: {
            DeltaPoly p = poly_const(params[static_cast<std::size_t>(n.index)].nominal, np);
            std::vector<int> e(np, 0);
            e[static_cast<std::size_t>(n.index)] = 1;
            p[e] = params[static_cast<std::size_t>(n.index)].half;
            return p;
        }
        case Node::Op::Add: return poly_add(to_poly(*n.a, params, text), to_poly(*n.b, params, text), 1.0);
        case Node::Op::Sub: return poly_add(to_poly(*n.a, params, text), to_poly(*n.b, params, text), -1.0);
        case Node::Op::Mul: return poly_mul(to_poly(*n.a, params, text), to_poly(*n.b, params, text), text);
        case Node::Op::Div: return poly_scale(to_poly(*n.a, params, text), 1.0 / eval_node(*n.b, VectorXd()));
        case Node::Op::Neg: return poly_scale(to_poly(*n.a, params, text), -1.0);
        case Node::Op::Pow: {
            const DeltaPoly b = to_poly(*n.a, params, text);
            DeltaPoly r = poly_const(1.0, np);
            for (int k = 0; k < n.exponent; ++k) r = poly_mul(r, b, text);
            return r;
        }
    }
    return {};
}

DeltaPoly expr_poly(const ParamExpression& e, const std::vector<UncertainParameter>& params) {
    DeltaPoly p = to_poly(*e.root(), params, e.text());
    for (auto it = p.begin(); it != p.end();) it = it->second == 0.0 ? p.erase(it) : std::next(it);
    return p;
}

void check_params(const std::vector<UncertainParameter>& params) {
    if (params.empty()) throw InvalidArgument("parameters: at least one uncertain parameter is needed");
    for (std::size_t i = 0; i < params.size(); ++i) {
        const auto& p = params[i];
        const std::string at = "parameters[" + std::to_string(i) + "]";
        bool ident = !p.name.empty() && (std::isalpha(static_cast<unsigned char>(p.name[0])) || p.name[0] == '_');
        for (char c : p.name) ident = ident && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
        if (!ident) throw InvalidArgument(at + ".name: \"" + p.name + "\" is not an identifier (a letter or '_', then letters, digits, '_')");
        for (std::size_t j = 0; j < i; ++j)
            if (params[j].name == p.name) throw InvalidArgument(at + ".name: \"" + p.name + "\" is given twice");
        if (!std::isfinite(p.nominal) || !std::isfinite(p.half) || !(p.half > 0.0))
            throw InvalidArgument(at + ": need a finite nominal value and a range of positive width");
    }
}

ParamExpression parse_at(const std::string& text, const std::vector<UncertainParameter>& params, const std::string& field) {
    try {
        return ParamExpression::parse(text, params);
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(field + ": " + e.what());
    }
}

}  // namespace

ParamExpression ParamExpression::parse(const std::string& text, const std::vector<UncertainParameter>& params) {
    if (text.size() > kMaxExprChars)
        throw InvalidArgument("expression of " + std::to_string(text.size()) + " characters, at most " + std::to_string(kMaxExprChars));
    ParamExpression e;
    e.text_ = text;
    e.root_ = Parser(e.text_, params).parse();
    // division by a constant: the constant must be finite and nonzero
    std::vector<const Node*> stack{e.root_.get()};
    while (!stack.empty()) {
        const Node* n = stack.back();
        stack.pop_back();
        if (n->op == Node::Op::Div) {
            const double d = eval_node(*n->b, VectorXd());
            if (!(std::isfinite(d) && d != 0.0)) throw InvalidArgument("expression \"" + text + "\": division by zero");
        }
        if (n->a) stack.push_back(n->a.get());
        if (n->b) stack.push_back(n->b.get());
    }
    return e;
}

ParamExpression ParamExpression::constant(double v) {
    ParamExpression e;
    auto n = std::make_shared<Node>();
    n->value = v;
    e.root_ = n;
    e.text_ = std::to_string(v);
    return e;
}

double ParamExpression::evaluate(const VectorXd& p) const { return eval_node(*root_, p); }
bool ParamExpression::is_constant() const { return root_->constant; }

// ---------------------------------------------------------------------------------------
// Parametric plants
// ---------------------------------------------------------------------------------------

Index ParametricPlant::nx() const {
    if (form == "tf") return static_cast<Index>(den.size()) - 1;
    return static_cast<Index>(A.size());
}
Index ParametricPlant::nu() const { return form == "tf" ? 1 : static_cast<Index>(D.front().size()); }
Index ParametricPlant::ny() const { return form == "tf" ? 1 : static_cast<Index>(D.size()); }

VectorXd ParametricPlant::physical(const VectorXd& delta) const {
    VectorXd p(static_cast<Index>(params.size()));
    for (std::size_t i = 0; i < params.size(); ++i)
        p(static_cast<Index>(i)) = params[i].nominal + params[i].half * delta(static_cast<Index>(i));
    return p;
}

namespace {
MatrixXd eval_matrix(const std::vector<std::vector<ParamExpression>>& E, Index rows, Index cols, const VectorXd& p) {
    MatrixXd M(rows, cols);
    for (Index i = 0; i < rows; ++i)
        for (Index j = 0; j < cols; ++j) M(i, j) = E[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].evaluate(p);
    return M;
}
}  // namespace

StateSpace ParametricPlant::at(const VectorXd& p) const {
    if (form == "tf") {
        Poly n, d;
        for (const auto& e : num) n.push_back(e.evaluate(p));
        for (const auto& e : den) d.push_back(e.evaluate(p));
        return to_ss(TransferFunction(n, d));
    }
    return StateSpace(eval_matrix(A, nx(), nx(), p), eval_matrix(B, nx(), nu(), p), eval_matrix(C, ny(), nx(), p),
                      eval_matrix(D, ny(), nu(), p));
}

MatrixXcd ParametricPlant::response(const VectorXd& p, cd s) const {
    if (form == "tf") {
        cd n = 0.0, d = 0.0;
        for (const auto& e : num) n = n * s + e.evaluate(p);
        for (const auto& e : den) d = d * s + e.evaluate(p);
        return MatrixXcd::Constant(1, 1, n / d);
    }
    const MatrixXd Ae = eval_matrix(A, nx(), nx(), p), Be = eval_matrix(B, nx(), nu(), p), Ce = eval_matrix(C, ny(), nx(), p),
                   De = eval_matrix(D, ny(), nu(), p);
    if (nx() == 0) return De.cast<cd>();
    const MatrixXcd R = (s * MatrixXcd::Identity(nx(), nx()) - Ae.cast<cd>()).partialPivLu().solve(Be.cast<cd>());
    return Ce.cast<cd>() * R + De.cast<cd>();
}

ParametricPlant parametric_tf(const std::vector<UncertainParameter>& params, const std::vector<std::string>& num,
                              const std::vector<std::string>& den) {
    check_params(params);
    ParametricPlant pp;
    pp.params = params;
    pp.form = "tf";
    if (den.empty()) throw InvalidArgument("den: must not be empty");
    if (num.empty()) throw InvalidArgument("num: must not be empty");
    if (num.size() > den.size())
        throw InvalidArgument("num: " + std::to_string(num.size()) + " coefficients, more than den's " + std::to_string(den.size()) +
                              " (improper)");
    for (std::size_t i = 0; i < num.size(); ++i) pp.num.push_back(parse_at(num[i], params, "num[" + std::to_string(i) + "]"));
    for (std::size_t i = 0; i < den.size(); ++i) pp.den.push_back(parse_at(den[i], params, "den[" + std::to_string(i) + "]"));
    if (!pp.den[0].is_constant())
        throw InvalidArgument("den[0]: \"" + den[0] + "\" depends on a parameter: the plant would be rational in it, which is "
                              "not supported; divide num and den by it and write the ratios with parameters of their own");
    const double d0 = pp.den[0].evaluate(VectorXd());
    if (!(std::isfinite(d0) && d0 != 0.0)) throw InvalidArgument("den[0]: must be a nonzero constant");
    return pp;
}

ParametricPlant parametric_ss(const std::vector<UncertainParameter>& params, const std::vector<std::vector<std::string>>& A,
                              const std::vector<std::vector<std::string>>& B, const std::vector<std::vector<std::string>>& C,
                              const std::vector<std::vector<std::string>>& D) {
    check_params(params);
    ParametricPlant pp;
    pp.params = params;
    pp.form = "ss";
    auto conv = [&](const std::vector<std::vector<std::string>>& M, const char* name, std::size_t rows, std::size_t cols) {
        if (M.size() != rows) throw InvalidArgument(std::string(name) + ": " + std::to_string(M.size()) + " rows, expected " + std::to_string(rows));
        std::vector<std::vector<ParamExpression>> E;
        for (std::size_t i = 0; i < rows; ++i) {
            if (M[i].size() != cols)
                throw InvalidArgument(std::string(name) + "[" + std::to_string(i) + "]: " + std::to_string(M[i].size()) +
                                      " entries, expected " + std::to_string(cols));
            E.emplace_back();
            for (std::size_t j = 0; j < cols; ++j)
                E.back().push_back(parse_at(M[i][j], params, std::string(name) + "[" + std::to_string(i) + "][" + std::to_string(j) + "]"));
        }
        return E;
    };
    if (D.empty() || D[0].empty()) throw InvalidArgument("D: must be at least 1 x 1");
    const std::size_t n = A.size(), ny = D.size(), nu = D[0].size();
    pp.A = conv(A, "A", n, n);
    pp.B = conv(B, "B", n, nu);
    pp.C = conv(C, "C", ny, n);
    pp.D = conv(D, "D", ny, nu);
    return pp;
}

// ---------------------------------------------------------------------------------------
// The LFT
// ---------------------------------------------------------------------------------------

namespace {

/// Orthonormal basis of the range of X (SVD; singular values above tol).
MatrixXd orth(const MatrixXd& X, double tol) {
    if (X.cols() == 0 || X.rows() == 0) return MatrixXd::Zero(X.rows(), 0);
    Eigen::JacobiSVD<MatrixXd> svd(X, Eigen::ComputeThinU);
    Index r = 0;
    while (r < svd.singularValues().size() && svd.singularValues()(r) > tol) ++r;
    return svd.matrixU().leftCols(r);
}

/// Orthonormal basis of the smallest A-invariant subspace containing range(B).
MatrixXd krylov_basis(const MatrixXd& A, const MatrixXd& B, double tol) {
    MatrixXd K = orth(B, tol);
    for (Index it = 0; it < A.rows() && K.cols() < A.rows(); ++it) {
        MatrixXd X(A.rows(), 2 * K.cols());
        X << K, A * K;
        MatrixXd K2 = orth(X, tol);
        if (K2.cols() == K.cols()) break;
        K = K2;
    }
    return K;
}

/// N = [[N11, N12], [N21, N22]] with blocks of channels per parameter.
struct ChainModel {
    MatrixXd N;                 // (m + R) x (m + Cc)
    std::vector<Index> reps;    // channels per parameter
    Index m() const {
        Index s = 0;
        for (Index r : reps) s += r;
        return s;
    }
};

/// Reduces block i to its controllable and then observable part (see the file comment of robstab.hpp).
void reduce_block(ChainModel& cm, std::size_t i, double rel_tol) {
    const Index m = cm.m(), rows = cm.N.rows(), cols = cm.N.cols();
    Index o = 0;
    for (std::size_t k = 0; k < i; ++k) o += cm.reps[k];
    const Index r = cm.reps[i];
    if (r == 0) return;
    std::vector<Index> orow, ocol;  // the other rows / columns
    for (Index k = 0; k < rows; ++k)
        if (k < o || k >= o + r) orow.push_back(k);
    for (Index k = 0; k < cols; ++k)
        if (k < o || k >= o + r) ocol.push_back(k);
    const MatrixXd Ab = cm.N.block(o, o, r, r);
    MatrixXd Bb(r, static_cast<Index>(ocol.size())), Cb(static_cast<Index>(orow.size()), r);
    for (std::size_t k = 0; k < ocol.size(); ++k) Bb.col(static_cast<Index>(k)) = cm.N.block(o, ocol[k], r, 1);
    for (std::size_t k = 0; k < orow.size(); ++k) Cb.row(static_cast<Index>(k)) = cm.N.block(orow[k], o, 1, r);
    const double scale = std::max({1.0, Ab.norm(), Bb.norm(), Cb.norm()});
    const double tol = rel_tol * scale;
    const MatrixXd V = krylov_basis(Ab, Bb, tol);
    const MatrixXd A1 = V.transpose() * Ab * V, C1 = Cb * V;
    const MatrixXd W = krylov_basis(A1.transpose(), C1.transpose(), tol);
    const MatrixXd T = V * W;  // r x r_new, orthonormal columns
    const Index rn = T.cols();
    if (rn == r) return;
    MatrixXd Nn(rows - r + rn, cols - r + rn);
    // rows: before block, block (Tᵀ ·), after; columns likewise (· T)
    MatrixXd L = MatrixXd::Zero(rows - r + rn, rows), Rt = MatrixXd::Zero(cols, cols - r + rn);
    for (Index k = 0; k < o; ++k) L(k, k) = 1.0;
    L.block(o, o, rn, r) = T.transpose();
    for (Index k = o + r; k < rows; ++k) L(k - r + rn, k) = 1.0;
    for (Index k = 0; k < o; ++k) Rt(k, k) = 1.0;
    Rt.block(o, o, r, rn) = T;
    for (Index k = o + r; k < cols; ++k) Rt(k, k - r + rn) = 1.0;
    Nn = L * cm.N * Rt;
    cm.N = Nn;
    cm.reps[i] = rn;
    (void)m;
}

UncertainPlant to_plant(const ChainModel& cm, Index nx, Index nu, Index ny) {
    const Index m = cm.m();
    const MatrixXd N11 = cm.N.topLeftCorner(m, m), N12 = cm.N.topRightCorner(m, nx + nu);
    const MatrixXd N21 = cm.N.bottomLeftCorner(nx + ny, m), N22 = cm.N.bottomRightCorner(nx + ny, nx + nu);
    MatrixXd A = N22.topLeftCorner(nx, nx), B(nx, m + nu), C(m + ny, nx), D(m + ny, m + nu);
    B << N21.topRows(nx), N22.topRightCorner(nx, nu);
    C << N12.leftCols(nx), N22.bottomLeftCorner(ny, nx);
    D << N11, N12.rightCols(nu), N21.bottomRows(ny), N22.bottomRightCorner(ny, nu);
    return UncertainPlant{StateSpace(A, B, C, D), cm.reps};
}

/// Largest relative difference between the LFT and the direct plant (file comment of robstab.hpp).
double lft_check(const ParametricPlant& pp, const UncertainPlant& up, const std::vector<VectorXd>& points,
                 const std::vector<cd>& s_points) {
    double worst = 0.0;
    for (const VectorXd& d : points) {
        const StateSpace G = upper_lft(up.P, up.structure_matrix(d), up.ndelta());
        const VectorXd p = pp.physical(d);
        for (cd s : s_points) {
            const MatrixXcd g1 = evalfr(G, s), g2 = pp.response(p, s);
            const double n2 = g2.norm(), e = (g1 - g2).norm();
            const double rel = n2 > 0.0 ? e / n2 : e;
            if (!std::isfinite(rel)) return std::numeric_limits<double>::infinity();
            worst = std::max(worst, rel);
        }
    }
    return worst;
}

}  // namespace

ParametricLft parametric_lft(const ParametricPlant& pp, unsigned seed) {
    const std::size_t np = pp.params.size();
    const Index nx = pp.nx(), nu = pp.nu(), ny = pp.ny();
    // S(δ) = [A B; C D](δ) as polynomials
    std::vector<std::vector<DeltaPoly>> S(static_cast<std::size_t>(nx + ny), std::vector<DeltaPoly>(static_cast<std::size_t>(nx + nu)));
    if (pp.form == "tf") {
        const double d0 = pp.den[0].evaluate(VectorXd());
        std::vector<DeltaPoly> a, b;  // a_i = d_i/d0, b_i = num padded / d0
        for (const auto& e : pp.den) a.push_back(poly_scale(expr_poly(e, pp.params), 1.0 / d0));
        for (std::size_t k = pp.num.size(); k < pp.den.size(); ++k) b.push_back({});
        for (const auto& e : pp.num) b.push_back(poly_scale(expr_poly(e, pp.params), 1.0 / d0));
        const std::size_t n = static_cast<std::size_t>(nx);
        // observable canonical form: A = [−a | I; 0], B_j = b_{j+1} − b_0 a_{j+1}, C = e1ᵀ, D = b_0.
        // (k ωn²/(s² + 2ζωn s + ωn²), k fixed, then needs ωn three times and ζ once; the hand-made LFT of
        // uncertainty.hpp needs ωn only twice because its state x2 = ẋ1/ωn depends on ωn, a
        // change of coordinates that a reduction in a fixed state basis cannot make.)
        for (std::size_t j = 0; j < n; ++j) S[j][0] = poly_scale(a[j + 1], -1.0);
        for (std::size_t i = 1; i < n; ++i) S[i - 1][i] = poly_const(1.0, np);
        if (n > 0) S[n][0] = poly_const(1.0, np);
        for (std::size_t j = 0; j < n; ++j)
            S[j][n] = poly_add(b[j + 1], poly_mul(b[0], a[j + 1], "num[0] * den"), -1.0);
        S[n][n] = b[0];
    } else {
        for (Index i = 0; i < nx + ny; ++i)
            for (Index j = 0; j < nx + nu; ++j) {
                const auto& E = i < nx ? (j < nx ? pp.A : pp.B) : (j < nx ? pp.C : pp.D);
                const Index ii = i < nx ? i : i - nx, jj = j < nx ? j : j - nx;
                S[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
                    expr_poly(E[static_cast<std::size_t>(ii)][static_cast<std::size_t>(jj)], pp.params);
            }
    }
    // chains, one per monomial; channel k belongs to parameter chan_param[k]
    const Index R = nx + ny, Cc = nx + nu;
    std::vector<int> chan_param;
    struct Link { Index row, col; double v; bool n11, n12, n21; };
    std::vector<Link> links;
    MatrixXd N22 = MatrixXd::Zero(R, Cc);
    for (Index r = 0; r < R; ++r)
        for (Index c = 0; c < Cc; ++c)
            for (const auto& [e, coef] : S[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)]) {
                if (coef == 0.0) continue;
                int deg = 0;
                for (int x : e) deg += x;
                if (deg == 0) {
                    N22(r, c) += coef;
                    continue;
                }
                Index prev = -1;
                for (std::size_t q = 0; q < np; ++q)
                    for (int t = 0; t < e[q]; ++t) {
                        const Index k = static_cast<Index>(chan_param.size());
                        chan_param.push_back(static_cast<int>(q));
                        if (static_cast<Index>(chan_param.size()) > kMaxChannels)
                            throw InvalidArgument("plant: the LFT needs more than " + std::to_string(kMaxChannels) +
                                                  " channels before reduction (too many or too high powers of the parameters)");
                        if (prev < 0) links.push_back({k, c, 1.0, false, true, false});
                        else links.push_back({k, prev, 1.0, true, false, false});
                        prev = k;
                    }
                links.push_back({r, prev, coef, false, false, true});
            }
    const Index m = static_cast<Index>(chan_param.size());
    // permutation: channels sorted by parameter (stable)
    std::vector<Index> order(static_cast<std::size_t>(m));
    for (Index k = 0; k < m; ++k) order[static_cast<std::size_t>(k)] = k;
    std::stable_sort(order.begin(), order.end(), [&](Index x, Index y) {
        return chan_param[static_cast<std::size_t>(x)] < chan_param[static_cast<std::size_t>(y)];
    });
    std::vector<Index> pos(static_cast<std::size_t>(m));
    for (Index k = 0; k < m; ++k) pos[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = k;
    ChainModel cm;
    cm.N = MatrixXd::Zero(m + R, m + Cc);
    cm.N.bottomRightCorner(R, Cc) = N22;
    for (const Link& l : links) {
        if (l.n11) cm.N(pos[static_cast<std::size_t>(l.row)], pos[static_cast<std::size_t>(l.col)]) += l.v;
        else if (l.n12) cm.N(pos[static_cast<std::size_t>(l.row)], m + l.col) += l.v;
        else cm.N(m + l.row, pos[static_cast<std::size_t>(l.col)]) += l.v;
    }
    cm.reps.assign(np, 0);
    for (int q : chan_param) ++cm.reps[static_cast<std::size_t>(q)];
    for (std::size_t q = 0; q < np; ++q)
        if (cm.reps[q] == 0)
            throw InvalidArgument("parameter '" + pp.params[q].name + "' does not enter the plant");

    // check points: the vertices (at most 64) and seeded random points of the box
    std::vector<VectorXd> pts;
    if (np <= 6)
        for (unsigned v = 0; v < (1u << np); ++v) {
            VectorXd d(static_cast<Index>(np));
            for (std::size_t q = 0; q < np; ++q) d(static_cast<Index>(q)) = (v >> q) & 1u ? 1.0 : -1.0;
            pts.push_back(d);
        }
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int k = 0; k < 16; ++k) {
        VectorXd d(static_cast<Index>(np));
        for (Index q = 0; q < d.size(); ++q) d(q) = U(rng);
        pts.push_back(d);
    }
    // s points ρ e^{jπ/3} over the nominal poles' magnitudes
    double rmin = 1.0, rmax = 1.0;
    {
        const StateSpace G0 = pp.at(pp.physical(VectorXd::Zero(static_cast<Index>(np))));
        if (G0.nx() > 0) {
            const VectorXcd p = G0.A.eigenvalues();
            rmax = 0.0;
            for (Index i = 0; i < p.size(); ++i) rmax = std::max(rmax, std::abs(p[i]));
            rmin = rmax;
            for (Index i = 0; i < p.size(); ++i)
                if (std::abs(p[i]) > 1e-8 * rmax) rmin = std::min(rmin, std::abs(p[i]));
            if (!(rmax > 0.0)) rmin = rmax = 1.0;
        }
    }
    std::vector<cd> sp;
    const double l0 = std::log10(rmin) - 1.0, l1 = std::log10(rmax) + 1.0;
    for (int k = 0; k < 6; ++k) sp.push_back(std::pow(10.0, l0 + (l1 - l0) * k / 5.0) * std::polar(1.0, M_PI / 3.0));

    ParametricLft out;
    out.chain_channels = m;
    out.check_points = static_cast<int>(pts.size());
    ChainModel red = cm;
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t q = 0; q < np; ++q) reduce_block(red, q, 1e-10);
    bool reduced_ok = true;
    for (Index r : red.reps) reduced_ok = reduced_ok && r > 0;
    if (reduced_ok && red.m() < m) {
        UncertainPlant up = to_plant(red, nx, nu, ny);
        const double e = lft_check(pp, up, pts, sp);
        if (e <= kLftCheckTol) {
            out.up = std::move(up);
            out.reduced = true;
            out.check_max_rel_error = e;
            return out;
        }
    }
    out.up = to_plant(cm, nx, nu, ny);
    out.check_max_rel_error = lft_check(pp, out.up, pts, sp);
    if (!(out.check_max_rel_error <= kLftCheckTol))
        throw NumericalFailure("the LFT of the parametric plant differs from direct substitution by " +
                               std::to_string(out.check_max_rel_error) + " (relative; at most " + std::to_string(kLftCheckTol) + ")");
    return out;
}

MatrixXd closed_loop_matrix(const StateSpace& G, const StateSpace& K) {
    const Index n = G.nx(), nk = K.nx();
    const MatrixXd I = MatrixXd::Identity(G.nu(), G.nu());
    Eigen::FullPivLU<MatrixXd> lu(I - K.D * G.D);
    if (!lu.isInvertible()) throw NumericalFailure("closed loop: I - D_K D is singular (ill-posed loop)");
    const MatrixXd E = lu.inverse();
    MatrixXd A(n + nk, n + nk);
    const MatrixXd Ux = E * K.D * G.C, Uk = E * K.C;  // u = Ux x + Uk xk
    A.topLeftCorner(n, n) = G.A + G.B * Ux;
    A.topRightCorner(n, nk) = G.B * Uk;
    A.bottomLeftCorner(nk, n) = K.B * (G.C + G.D * Ux);
    A.bottomRightCorner(nk, nk) = K.A + K.B * G.D * Uk;
    return A;
}

// ---------------------------------------------------------------------------------------
// The analysis
// ---------------------------------------------------------------------------------------

RobstabResult robstab(const ParametricPlant& pp, const StateSpace& K, const RobstabOptions& o) {
    if (!K.is_continuous()) throw InvalidArgument("controller: must be continuous (the parametric plant is continuous)");
    if (K.nu() != pp.ny() || K.ny() != pp.nu())
        throw InvalidArgument("controller: maps " + std::to_string(K.nu()) + " inputs to " + std::to_string(K.ny()) +
                              " outputs; the plant has " + std::to_string(pp.ny()) + " outputs and " + std::to_string(pp.nu()) +
                              " inputs (u = K y)");
    const Index np = static_cast<Index>(pp.params.size());
    RobstabResult r;
    auto direct_abscissa = [&](const VectorXd& delta) { return spectral_abscissa(closed_loop_matrix(pp.at(pp.physical(delta)), K)); };
    r.nominal_abscissa = direct_abscissa(VectorXd::Zero(np));
    if (!(r.nominal_abscissa < 0.0))
        throw NumericalFailure("the nominal closed loop is not stable (largest real part of its poles " +
                               std::to_string(r.nominal_abscissa) + " rad/s): robust stability is not defined");
    r.lft = parametric_lft(pp, o.seed);
    r.M = lft(r.lft.up.P, K);
    if (!(spectral_abscissa(r.M.A) < 0.0))
        throw NumericalFailure("the LFT's nominal closed loop is not stable although the direct one is");
    for (Index rep : r.lft.up.repetitions) r.structure.blocks.push_back({BlockType::RealScalar, rep});
    // exact lower bound (mu.hpp): one real block (real eigenvalues), or two with one of size 1
    r.lower_exact = np == 1 || (np == 2 && (r.lft.up.repetitions[0] == 1 || r.lft.up.repetitions[1] == 1));

    // the grid: two decades below the slowest to one above the fastest closed-loop pole
    const VectorXcd poles = r.M.A.eigenvalues();
    double pmin = std::numeric_limits<double>::infinity(), pmax = 0.0;
    for (Index i = 0; i < poles.size(); ++i) {
        pmin = std::min(pmin, std::abs(poles[i]));
        pmax = std::max(pmax, std::abs(poles[i]));
    }
    if (!(pmax > 0.0)) pmin = pmax = 1.0;
    const double lo = std::floor(std::log10(pmin)) - 2.0, hi = std::ceil(std::log10(pmax)) + 1.0;
    FrequencyGridOptions go;
    go.points_per_mode = 81;
    const std::vector<double> w = frequency_grid(r.M, lo, hi, o.base_points, go);
    r.sweep = mu_sweep(r.M, r.structure, w, o.mu);
    // The real-parameter peaks can be a fraction of a hertz wide: two more sweeps on linear
    // grids around the peaks (±1 %, then ±0.05 %), merged into the result.
    auto merge = [](MuSweep& a, const MuSweep& b) {
        std::vector<std::pair<double, MuBounds>> all;
        for (std::size_t i = 0; i < a.w.size(); ++i) all.emplace_back(a.w[i], a.bounds[i]);
        for (std::size_t i = 0; i < b.w.size(); ++i) all.emplace_back(b.w[i], b.bounds[i]);
        std::stable_sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        a.w.clear();
        a.bounds.clear();
        for (auto& [wk, bk] : all) {
            a.w.push_back(wk);
            a.bounds.push_back(std::move(bk));
        }
        if (b.peak_upper > a.peak_upper) { a.peak_upper = b.peak_upper; a.w_peak_upper = b.w_peak_upper; }
        if (b.peak_lower > a.peak_lower) { a.peak_lower = b.peak_lower; a.w_peak_lower = b.w_peak_lower; }
        a.peak_upper_complex = std::max(a.peak_upper_complex, b.peak_upper_complex);
    };
    for (const auto& [rel, n] : {std::pair{1e-2, 40}, std::pair{5e-4, 20}}) {
        std::vector<double> wl;
        for (double wc : {r.sweep.w_peak_upper, r.sweep.w_peak_lower})
            if (wc > 0.0)
                for (int i = 0; i <= n; ++i) wl.push_back(wc * (1.0 - rel + 2.0 * rel * i / n));
        std::sort(wl.begin(), wl.end());
        wl.erase(std::unique(wl.begin(), wl.end()), wl.end());
        if (!wl.empty()) merge(r.sweep, mu_sweep(r.M, r.structure, wl, o.mu));
    }
    // ω = 0 separately (the sweep's peak refinement works on log ω)
    {
        MuBounds b0 = mu_bounds(evalfr(r.M, cd(0.0, 0.0)), r.structure, o.mu);
        r.sweep.w.insert(r.sweep.w.begin(), 0.0);
        r.sweep.bounds.insert(r.sweep.bounds.begin(), b0);
        if (b0.upper.bound > r.sweep.peak_upper) { r.sweep.peak_upper = b0.upper.bound; r.sweep.w_peak_upper = 0.0; }
        if (b0.lower.bound > r.sweep.peak_lower) { r.sweep.peak_lower = b0.lower.bound; r.sweep.w_peak_lower = 0.0; }
        r.sweep.peak_upper_complex = std::max(r.sweep.peak_upper_complex, b0.upper_complex.bound);
    }
    const double inf = std::numeric_limits<double>::infinity();
    r.margin_lower = r.sweep.peak_upper > 0.0 ? 1.0 / r.sweep.peak_upper : inf;
    r.margin_upper = r.sweep.peak_lower > 0.0 ? 1.0 / r.sweep.peak_lower : inf;

    // the worst combination: the lower bound's Δ at its peak, put into the direct plant
    if (r.sweep.peak_lower > 0.0) {
        std::size_t ip = 0;
        for (std::size_t i = 0; i < r.sweep.w.size(); ++i)
            if (r.sweep.w[i] == r.sweep.w_peak_lower && r.sweep.bounds[i].lower.bound == r.sweep.peak_lower) ip = i;
        const MatrixXcd& Dl = r.sweep.bounds[ip].lower.Delta;
        RobstabWorst& wst = r.worst;
        wst.delta = VectorXd(np);
        Index off = 0;
        double imag = 0.0;
        for (Index q = 0; q < np; ++q) {
            wst.delta(q) = Dl(off, off).real();
            for (Index k = 0; k < r.lft.up.repetitions[static_cast<std::size_t>(q)]; ++k)
                imag = std::max({imag, std::abs(Dl(off + k, off + k).imag()), std::abs(Dl(off + k, off + k).real() - wst.delta(q))});
            off += r.lft.up.repetitions[static_cast<std::size_t>(q)];
        }
        // a real repeated scalar per parameter; rounding of the certificate only
        if (imag > 1e-9 * std::max(1.0, wst.delta.lpNorm<Eigen::Infinity>()))
            throw NumericalFailure("the lower bound's perturbation is not a real repeated scalar per parameter");
        wst.parameters = pp.physical(wst.delta);
        wst.w = r.sweep.w_peak_lower;
        const VectorXcd ev = closed_loop_matrix(pp.at(wst.parameters), K).eigenvalues();
        Index kb = 0;
        wst.abscissa = -inf;
        for (Index i = 0; i < ev.size(); ++i) {
            if (std::abs(ev[i] - cd(0.0, wst.w)) < std::abs(ev[kb] - cd(0.0, wst.w))) kb = i;
            wst.abscissa = std::max(wst.abscissa, ev[i].real());
        }
        wst.critical_pole = ev.size() ? ev[kb] : cd(0.0, 0.0);
        wst.pole_distance_rel = std::abs(wst.critical_pole - cd(0.0, wst.w)) / std::max(1.0, wst.w);
        // same tolerance and reason as the LFT check: closed-loop eigenvalues to eps × conditioning
        if (!(wst.pole_distance_rel <= kLftCheckTol))
            throw NumericalFailure("the lower bound's worst combination does not put a closed-loop pole at the peak frequency "
                                   "(relative distance " + std::to_string(wst.pole_distance_rel) + ")");
        wst.found = true;
    }

    std::mt19937 rng(o.seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    auto vertex = [&](unsigned long v) {
        VectorXd d(np);
        for (Index q = 0; q < np; ++q) d(q) = (v >> q) & 1ul ? 1.0 : -1.0;
        return d;
    };
    auto random_vertex = [&]() {
        VectorXd d(np);
        for (Index q = 0; q < np; ++q) d(q) = U(rng) >= 0.0 ? 1.0 : -1.0;
        return d;
    };
    const bool all_vertices_fit = np < 20 && (1l << np) <= 1024;
    // the guaranteed margin, checked by eigenvalues at vertices and random points inside it
    if (std::isfinite(r.margin_lower)) {
        r.sample_scale = 0.999 * r.margin_lower;
        std::vector<VectorXd> pts;
        const long nv = all_vertices_fit ? (1l << np) : 1024;
        for (long v = 0; v < nv; ++v) pts.push_back(all_vertices_fit ? vertex(static_cast<unsigned long>(v)) : random_vertex());
        for (int k = 0; k < o.sample_points; ++k) {
            VectorXd d(np);
            for (Index q = 0; q < np; ++q) d(q) = U(rng);
            pts.push_back(d);
        }
        r.sample_max_abscissa = -inf;
        for (const VectorXd& d : pts) {
            const double a = direct_abscissa(r.sample_scale * d);
            r.sample_max_abscissa = std::max(r.sample_max_abscissa, a);
            if (!(a < 0.0))
                throw NumericalFailure("the guaranteed margin " + std::to_string(r.margin_lower) +
                                       " (1/peak of the mu upper bound) is contradicted: a combination at box scale " +
                                       std::to_string(r.sample_scale) + " is unstable (a mu peak between grid points?)");
        }
        r.sample_points = static_cast<int>(pts.size());
    }

    // vertex search (heuristic): rays to vertices, first loss of stability by scan + bisection
    {
        RobstabVertexSearch& vs = r.vertex;
        vs.exhaustive = np < 20 && (1l << np) <= o.vertex_rays;
        const long nr = vs.exhaustive ? (1l << np) : o.vertex_rays;
        vs.k_hi = std::isfinite(r.margin_upper) ? 3.0 * r.margin_upper : (std::isfinite(r.margin_lower) ? 3.0 * r.margin_lower : 1e3);
        vs.k_min = inf;
        const int n_scan = 60;
        for (long v = 0; v < nr; ++v) {
            const VectorXd u = vs.exhaustive ? vertex(static_cast<unsigned long>(v)) : random_vertex();
            double klo = 0.0;
            for (int j = 1; j <= n_scan; ++j) {
                const double k = vs.k_hi * j / n_scan;
                if (k >= vs.k_min) break;
                ++vs.evaluations;
                if (direct_abscissa(k * u) >= 0.0) {
                    double khi = k;
                    for (int it = 0; it < 60 && khi - klo > 4e-16 * khi; ++it) {
                        const double mid = 0.5 * (klo + khi);
                        ++vs.evaluations;
                        (direct_abscissa(mid * u) >= 0.0 ? khi : klo) = mid;
                    }
                    vs.k_min = khi;
                    vs.delta = khi * u;
                    break;
                }
                klo = k;
            }
        }
        vs.rays = static_cast<int>(nr);
        // a destabilizing point below the guaranteed margin contradicts it (relative 1e-6: the
        // bisection is to machine precision, the eigenvalue sign decision ~1e-9 relative)
        if (std::isfinite(r.margin_lower) && vs.k_min < r.margin_lower * (1.0 - 1e-6))
            throw NumericalFailure("the vertex search found an unstable combination at box scale " + std::to_string(vs.k_min) +
                                   ", below the guaranteed margin " + std::to_string(r.margin_lower));
    }
    return r;
}

}  // namespace dobshape
