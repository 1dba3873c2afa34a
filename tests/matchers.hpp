#pragma once
/// \file matchers.hpp
/// \brief Shared test helpers: an Eigen matrix matcher that stores its expected value
///        and prints both on failure.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <initializer_list>
#include <sstream>

namespace dobshape::test {

/// An r x c matrix from its entries in row-major order (v must hold r*c values).
inline Eigen::MatrixXd mat(Eigen::Index r, Eigen::Index c, std::initializer_list<double> v) {
    Eigen::MatrixXd M(r, c);
    auto it = v.begin();
    for (Eigen::Index i = 0; i < r; ++i)
        for (Eigen::Index j = 0; j < c; ++j) M(i, j) = *it++;
    return M;
}

/// Matches when ||actual - expected||_max <= abs_tol + rel_tol * ||expected||_max.
class MatrixNear : public Catch::MatcherBase<Eigen::MatrixXd> {
public:
    MatrixNear(Eigen::MatrixXd expected, double rel_tol, double abs_tol = 0.0)
        : expected_(std::move(expected)), rel_(rel_tol), abs_(abs_tol) {}
    bool match(const Eigen::MatrixXd& actual) const override {
        if (actual.rows() != expected_.rows() || actual.cols() != expected_.cols()) return false;
        const double scale = expected_.size() ? expected_.cwiseAbs().maxCoeff() : 0.0;
        const double err = expected_.size() ? (actual - expected_).cwiseAbs().maxCoeff() : 0.0;
        return err <= abs_ + rel_ * scale;
    }
    std::string describe() const override {
        std::ostringstream os;
        os << "is within rel " << rel_ << " / abs " << abs_ << " of\n" << expected_;
        return os.str();
    }

private:
    Eigen::MatrixXd expected_;
    double rel_, abs_;
};

inline MatrixNear IsNear(const Eigen::MatrixXd& e, double rel, double abs = 0.0) { return MatrixNear(e, rel, abs); }

}  // namespace dobshape::test

namespace Catch {
template <>
struct StringMaker<Eigen::MatrixXd> {
    static std::string convert(const Eigen::MatrixXd& m) {
        std::ostringstream os;
        os << "\n" << m;
        return os.str();
    }
};
}  // namespace Catch
