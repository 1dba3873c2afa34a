#pragma once
/// \file mu_detail.hpp
/// \brief Internals shared by the μ sources (mu_structure.cpp, mu_upper.cpp, mu_lower.cpp,
///        mu_sweep.cpp): block offsets, input checks, the small fixed-capacity matrix type,
///        and the upper-bound routine the sweep calls directly. Private to src/robust: users
///        include robust/mu.hpp.
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "robust/mu.hpp"

namespace dobshape::mu_detail {

using cd = std::complex<double>;

inline constexpr double kEps = std::numeric_limits<double>::epsilon();
inline constexpr cd kJ(0.0, 1.0);
inline bool is_scalar_type(BlockType t) { return t != BlockType::ComplexFull; }
inline std::vector<Index> offsets(const BlockStructure& s) {
    std::vector<Index> o;
    Index a = 0;
    for (const Block& b : s.blocks) {
        o.push_back(a);
        a += b.size;
    }
    return o;
}
inline void check_matrix(const MatrixXcd& M, const BlockStructure& s, const char* who) {
    s.validate();
    if (M.rows() != s.dim() || M.cols() != s.dim())
        throw InvalidArgument(std::string(who) + ": M must be " + std::to_string(s.dim()) + "x" + std::to_string(s.dim()));
    if (!M.allFinite()) throw InvalidArgument(std::string(who) + ": M has non-finite entries");
}

/// The lower-bound machinery is written once for a complex matrix type CM: MatrixXcd in
/// general, and a dynamic matrix with a small compile-time maximum size (no heap
/// allocation in the inner loop) when dim ≤ kSmall — the Fig. 9 problem is 3×3.
inline constexpr Index kSmall = 4;
using SmallCMat = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, 0, kSmall, kSmall>;

/// The D–G (use_g) or complex D (!use_g, \p s already complexified) upper bound of mu.hpp,
/// without the input check; \p warm and \p lower_known as mu_upper_mixed(). mu_upper.cpp.
MuUpperBound upper_impl(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                        const MuUpperBound* warm, double lower_known);

/// The elimination search of mu_lower_scalar.cpp (structures of size-1 scalar blocks): at most
/// kScalarSearchMaxBlocks blocks and a grid of at most kScalarSearchMaxDim dimensions.
inline constexpr Index kScalarSearchMaxBlocks = 6;
inline constexpr int kScalarSearchMaxDim = 3;

struct ScalarSearchResult {
    double bound = 0.0;   ///< certified (0: none found)
    MatrixXcd Delta;      ///< the destabilizing Δ (empty when bound = 0)
    double sigma_min = 0.0;
    bool complete = false;  ///< the search ran over the whole space and its best point was certified
    int grid_dim = -1, grid_points = 0;
    long evaluations = 0;
};

/// The grid dimension of the elimination search for (M, s), or −1 when it does not apply
/// (a block of size > 1, more than kScalarSearchMaxBlocks blocks, one real scalar alone, or
/// a grid of more than kScalarSearchMaxDim dimensions). mu_lower_scalar.cpp.
int scalar_search_dim(const MatrixXcd& M, const BlockStructure& s);
/// The elimination search (mu.hpp, lower bound); \p mu_known a certified lower bound (or 0)
/// that sets the grid's range, \p fine the resolution of MuOptions::exhaustive_lower.
ScalarSearchResult scalar_lower_search(const MatrixXcd& M, const BlockStructure& s, double mu_known, bool fine);

}  // namespace dobshape::mu_detail
