#include "synthesis/dob.hpp"

#include <string>

#include "linalg/dense.hpp"
#include "lti/hidden_modes.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

//! [q_filter]
StateSpace q_filter(const StateSpace& G, const StateSpace& K_dob) {
    if (G.nu() != G.ny()) throw InvalidArgument("q_filter: the plant must be square (Eq. 9 needs G^-1)");
    if (K_dob.nu() != G.ny() || K_dob.ny() != G.nu())
        throw InvalidArgument("q_filter: K_DOB must be " + std::to_string(G.nu()) + "x" + std::to_string(G.ny()));
    const StateSpace KG = series(G, K_dob);  // K G
    const Index m = G.nu();
    // One copy of K G: feedback(KG, I, +) = (I − KG)⁻¹ KG (the static gain I in the feedback
    // path adds no state), and (I − KG)⁻¹ KG = KG (I − KG)⁻¹ (push-through), so
    // Q = −feedback(KG, I, +) = −KG (I − KG)⁻¹ with the order of K G. Its D term is
    // −(I − D_KG)⁻¹ D_KG, exactly 0 when K G is strictly proper (no I − I cancellation, as
    // the equivalent form Q = I − (I − KG)⁻¹ would have).
    return negate(feedback(KG, StateSpace::gain(MatrixXd::Identity(m, m), G.Ts), FeedbackSign::Positive));
}
//! [q_filter]

MatrixXcd k_dob_from_q(const MatrixXcd& Q, const MatrixXcd& G) {
    const Index m = Q.rows();
    if (Q.cols() != m || G.rows() != m || G.cols() != m)
        throw InvalidArgument("k_dob_from_q: Q and G must be square and of equal size");
    const MatrixXcd I = MatrixXcd::Identity(m, m);
    return -dense::FullPivLU<MatrixXcd>(I - Q).solve(Q * dense::FullPivLU<MatrixXcd>(G).inverse());
}

//! [dob_controller]
StateSpace dob_controller(const StateSpace& G, const StateSpace& K_x, const StateSpace* K_dob, Fig3Reading reading) {
    const Index ny = G.ny(), nu = G.nu();
    if (K_x.nu() != ny || K_x.ny() != nu) throw InvalidArgument("dob_controller: K_x has the wrong dimensions");
    // e = y − r from [r; y]
    MatrixXd E(ny, 2 * ny);
    E << -MatrixXd::Identity(ny, ny), MatrixXd::Identity(ny, ny);
    const StateSpace err = StateSpace::gain(E, G.Ts);
    MatrixXd Py(ny, 2 * ny);
    Py << MatrixXd::Zero(ny, ny), MatrixXd::Identity(ny, ny);
    const StateSpace pick_y = StateSpace::gain(Py, G.Ts);
    StateSpace ux = series(err, K_x);  // u_x = K_x (y − r)
    if (K_dob == nullptr) return ux;
    if (K_dob->nu() != ny || K_dob->ny() != nu) throw InvalidArgument("dob_controller: K_DOB has the wrong dimensions");
    if (reading == Fig3Reading::InnerLoop) {
        // u_x + K_DOB y, the two channels side by side: controllable from [r; y] whenever K_x and
        // K_DOB are, but where both have an integrator the two integrators feed one output u,
        // and the combination of them that u does not see is a hidden mode at s = 0 (z = 1):
        // the map [r; y] → u = [−K_x, K_x + K_DOB] has a residue of rank rank[R_x, R_DOB] there,
        // not rank R_x + rank R_DOB. Exactly those directions (the PBH null space at zero
        // frequency) are removed; every other state is kept, and a realization without such a
        // mode is returned untouched.
        return remove_dc_hidden_modes(parallel(ux, series(pick_y, *K_dob))).sys;
    }
    // Classical: u = (I − K_DOB G) u_x + K_DOB y, realized as u = u_x + K_DOB (y − G u_x) so that
    // K_DOB appears once. The expanded sum (I − K_DOB G) u_x + K_DOB y holds two copies of K_DOB;
    // with an integrating K_DOB (a weight pole at s = 0) the difference of the copies is a hidden
    // mode at s = 0 that no state-space check can tell from instability.
    MatrixXd Pux(nu, nu + ny);
    Pux << MatrixXd::Identity(nu, nu), MatrixXd::Zero(nu, ny);
    const StateSpace ux_y = vstack(ux, pick_y);  // [r; y] → [u_x; y]
    const StateSpace innovation = hstack(negate(G), StateSpace::gain(MatrixXd::Identity(ny, ny), G.Ts));  // y − G u_x
    const StateSpace u = parallel(StateSpace::gain(Pux, G.Ts), series(innovation, *K_dob));
    return series(ux_y, u);
}
//! [dob_controller]

StateSpace dob_closed_loop(const StateSpace& G, const StateSpace& C) {
    const Index ny = G.ny(), nu = G.nu(), n = G.nx();
    if (C.nu() != 2 * ny || C.ny() != nu) throw InvalidArgument("dob_closed_loop: controller must map [r; y] to u");
    // P: w = [r; d], u;  z = [y; u];  measurements [r; y] (the controller's inputs).
    MatrixXd B(n, 2 * ny + nu);
    B << MatrixXd::Zero(n, 2 * ny), G.B;
    MatrixXd Cm(ny + nu + 2 * ny, n);
    Cm << G.C, MatrixXd::Zero(nu, n), MatrixXd::Zero(ny, n), G.C;
    MatrixXd D = MatrixXd::Zero(ny + nu + 2 * ny, 2 * ny + nu);
    D.block(0, ny, ny, ny) = MatrixXd::Identity(ny, ny);             // y = G u + d
    D.block(0, 2 * ny, ny, nu) = G.D;
    D.block(ny, 2 * ny, nu, nu) = MatrixXd::Identity(nu, nu);        // z_u = u
    D.block(ny + nu, 0, ny, ny) = MatrixXd::Identity(ny, ny);        // meas r
    D.block(2 * ny + nu, ny, ny, ny) = MatrixXd::Identity(ny, ny);   // meas y
    D.block(2 * ny + nu, 2 * ny, ny, nu) = G.D;
    return lft(StateSpace(G.A, B, Cm, D, G.Ts), C);
}

//! [dob_output_sensitivity]
StateSpace dob_output_sensitivity(const StateSpace& G, const StateSpace& K_x, const StateSpace* K_dob,
                                  Fig3Reading reading) {
    const StateSpace cl = dob_closed_loop(G, dob_controller(G, K_x, K_dob, reading));
    const Index ny = G.ny();
    // rows: y (first ny outputs); columns: d (inputs ny..2ny)
    return StateSpace(cl.A, cl.B.middleCols(ny, ny), cl.C.topRows(ny), cl.D.block(0, ny, ny, ny), cl.Ts);
}
//! [dob_output_sensitivity]

}  // namespace dobshape
