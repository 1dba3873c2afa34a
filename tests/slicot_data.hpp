#pragma once
/// \file slicot_data.hpp
/// \brief Readers for SLICOT's example data (tests/data/slicot, external test data) and the
///        printed-precision bound used to compare a controller with a printed one.
#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "linalg/dense.hpp"
#include "lti/state_space.hpp"

namespace dobshape::test::slicot {

/// The whole file as whitespace-separated tokens after its first (heading) line, as the
/// example programs read it with list-directed READ.
inline std::vector<std::string> tokens_after_heading(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> t;
    std::string w;
    while (in >> w) t.push_back(w);
    return t;
}

/// Reads an r x c matrix row by row ((X(I,J), J = 1,c), I = 1,r) from tokens at position pos.
inline Eigen::MatrixXd read_rows(const std::vector<std::string>& t, std::size_t& pos, Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
        for (Eigen::Index j = 0; j < c; ++j) {
            if (pos >= t.size()) throw std::runtime_error("slicot data: too few numbers");
            M(i, j) = std::stod(t[pos++]);
        }
    return M;
}

/// The printed matrices of a .res file: the numeric lines after each heading line that
/// contains `title` (e.g. "matrix AK"), up to the next heading.
inline Eigen::MatrixXd read_printed(const std::string& path, const std::string& title) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::string line;
    bool inside = false;
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
        if (line.find(title) != std::string::npos) {
            inside = true;
            continue;
        }
        if (!inside) continue;
        if (line.find_first_not_of(" \t\r") == std::string::npos) {
            if (!rows.empty()) break;
            continue;
        }
        if (line.find("The ") != std::string::npos) break;
        std::istringstream ls(line);
        std::vector<double> r;
        double x;
        while (ls >> x) r.push_back(x);
        rows.push_back(r);
    }
    if (rows.empty()) throw std::runtime_error(path + ": no matrix under \"" + title + "\"");
    Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
        if (rows[i].size() != rows[0].size()) throw std::runtime_error(path + ": ragged matrix");
        for (std::size_t j = 0; j < rows[i].size(); ++j)
            M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
    }
    return M;
}

/// The printed controller (AK, BK, CK, DK) of a .res file, with sample time Ts.
inline StateSpace printed_controller(const std::string& res, double Ts = 0.0) {
    return StateSpace(read_printed(res, "matrix AK"), read_printed(res, "matrix BK"), read_printed(res, "matrix CK"),
                      read_printed(res, "matrix DK"), Ts);
}

/// First-order bound, entry by entry, on |K(p) − K_printed(p)| caused by printing every entry
/// of (A, B, C, D) to h (h = 5e-5 for 4 decimals): with R = (pI − A)⁻¹, P = R B, Q = C R,
/// ΔK = ΔD + ΔC P + Q ΔB + Q ΔA P + O(h²), so
/// |ΔK_ij| ≤ h (1 + Σ_k |P_kj| + Σ_k |Q_ik| + (Σ_k |Q_ik|)(Σ_l |P_lj|)).
/// The second-order remainder is below the first-order term times h·n·‖R‖_max/(1 − h·n·‖R‖_max)
/// (Neumann series of (I − R ΔA)⁻¹); `second_order_factor` returns that factor.
struct PrintedBound {
    Eigen::MatrixXd bound;       ///< first-order bound per entry
    double second_order = 0.0;   ///< h·n·‖R‖_max/(1 − h·n·‖R‖_max), +inf if ≥ 1
};

inline PrintedBound printed_precision_bound(const StateSpace& K, std::complex<double> p, double h) {
    using cd = std::complex<double>;
    const Eigen::Index n = K.nx();
    const Eigen::MatrixXcd R =
        dobshape::dense::PartialPivLU<Eigen::MatrixXcd>(p * Eigen::MatrixXcd::Identity(n, n) - K.A.cast<cd>()).solve(Eigen::MatrixXcd::Identity(n, n));
    const Eigen::MatrixXd P = (R * K.B.cast<cd>()).cwiseAbs();
    const Eigen::MatrixXd Q = (K.C.cast<cd>() * R).cwiseAbs();
    PrintedBound b;
    b.bound.resize(K.ny(), K.nu());
    for (Eigen::Index i = 0; i < K.ny(); ++i)
        for (Eigen::Index j = 0; j < K.nu(); ++j) {
            const double sp = P.col(j).sum(), sq = Q.row(i).sum();
            b.bound(i, j) = h * (1.0 + sp + sq + sq * sp);
        }
    const double x = h * static_cast<double>(n) * (n ? R.cwiseAbs().maxCoeff() : 0.0);
    b.second_order = x < 1.0 ? x / (1.0 - x) : std::numeric_limits<double>::infinity();
    return b;
}

}  // namespace dobshape::test::slicot
